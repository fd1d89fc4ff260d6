#include "core/util/config_error.h"

namespace birdseye::util {
namespace {
std::string Compose(const std::string& file, const std::string& field, const std::string& msg) {
  return file + ": " + (field.empty() ? "" : field + ": ") + msg;
}
}  // namespace

ConfigError::ConfigError(const std::string& file, const std::string& field,
                         const std::string& message)
    : std::runtime_error(Compose(file, field, message)), file_(file), field_(field) {}

}  // namespace birdseye::util
