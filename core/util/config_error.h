#pragma once
// Start-up errors: bad configuration, calibration or input files. Thrown while loading, caught
// in main, printed, and turned into a non-zero exit status. Never thrown per frame.
#include <cstdio>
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

// For Options::Check(std::string* why): stores the reason (naming the option as the user types
// it and its accepted range) when why is given, and returns false, so a check reads
// `if (x < 0) return Reject(why, "--x: expected >= 0, got ...");`.
inline bool Reject(std::string* why, const std::string& reason) {
  if (why) *why = reason;
  return false;
}

// A value as an option error shows it ("0.5", "1e+300", "nan", "-3"): %g, six significant digits.
inline std::string FormatNumber(double value) {
  char text[32];
  std::snprintf(text, sizeof(text), "%g", value);
  return text;
}

}  // namespace birdseye::util
