#include "core/util/yaml_fields.h"

#include <filesystem>

namespace birdseye::util {

YAML::Node LoadYamlFile(const std::string& path) {
  if (!std::filesystem::is_regular_file(path)) throw ConfigError(path, "", "file not found");
  try {
    return YAML::LoadFile(path);
  } catch (const YAML::ParserException& e) {
    throw ConfigError(path, "",
                      "malformed YAML at line " + std::to_string(e.mark.line + 1) + ", column " +
                          std::to_string(e.mark.column + 1) + ": " + e.msg);
  } catch (const YAML::Exception& e) {
    throw ConfigError(path, "", std::string("cannot read YAML: ") + e.what());
  }
}

}  // namespace birdseye::util
