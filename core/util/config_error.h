#pragma once
// Start-up errors: bad configuration, calibration or input files. Thrown while loading, caught
// in main, printed, and turned into a non-zero exit status. Never thrown per frame.
#include <stdexcept>
#include <string>

namespace birdseye::util {

// An error in a named file. what() reads "FILE: FIELD: MESSAGE" (FIELD omitted when empty).
class ConfigError : public std::runtime_error {
 public:
  ConfigError(const std::string& file, const std::string& field, const std::string& message);
  const std::string& file() const { return file_; }
  const std::string& field() const { return field_; }

 private:
  std::string file_;
  std::string field_;
};

}  // namespace birdseye::util
