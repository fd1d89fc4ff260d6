#include "core/util/error.h"

#include <filesystem>

namespace birdseye::util {
namespace {
std::string Compose(const std::string& file, const std::string& field, const std::string& msg) {
  return file + ": " + (field.empty() ? "" : field + ": ") + msg;
}
}  // namespace

ConfigError::ConfigError(const std::string& file, const std::string& field,
                         const std::string& message)
    : std::runtime_error(Compose(file, field, message)), file_(file), field_(field) {}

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
