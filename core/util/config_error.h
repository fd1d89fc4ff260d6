#pragma once
// Start-up errors: bad configuration, calibration or input files. Thrown while loading, caught
// in main, printed, and turned into a non-zero exit status. Never thrown per frame.
#include <cstdio>
#include <limits>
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

// The accepted values of a number: finite, within [lo, hi] (an open end refuses the bound
// itself), in `unit`. Describe() reads "[0, 2] m", "(0, 1e+06] px", "any finite value".
struct Range {
  double lo = -std::numeric_limits<double>::max();  // smallest accepted value
  double hi = std::numeric_limits<double>::max();   // largest accepted value
  bool lo_open = false;                             // true: lo itself is refused (> lo)
  bool hi_open = false;                             // true: hi itself is refused (< hi)
  std::string unit;                                 // "m", "rad", "px", "" (none)

  bool Contains(double value) const;
  std::string Describe() const;
};

// Common ranges of birdseye's files.
Range AtLeast(double lo, const std::string& unit = "");        // [lo, max]
Range Positive(double hi, const std::string& unit = "");       // (0, hi]
Range Within(double lo, double hi, const std::string& unit = "");  // [lo, hi]

// value when it is finite and in range; else throws ConfigError(file, field, "expected a finite
// number in RANGE, got VALUE").
double CheckRange(double value, const Range& range, const std::string& file, const std::string& field);

}  // namespace birdseye::util
