#include "core/util/config_error.h"

#include <cmath>

namespace birdseye::util {
namespace {
std::string Compose(const std::string& file, const std::string& field, const std::string& msg) {
  return file + ": " + (field.empty() ? "" : field + ": ") + msg;
}
}  // namespace

ConfigError::ConfigError(const std::string& file, const std::string& field,
                         const std::string& message)
    : std::runtime_error(Compose(file, field, message)), file_(file), field_(field) {}

bool Range::Contains(double v) const {
  if (!std::isfinite(v)) return false;
  if (lo_open ? !(v > lo) : !(v >= lo)) return false;
  if (hi_open ? !(v < hi) : !(v <= hi)) return false;
  return true;
}

std::string Range::Describe() const {
  const double big = std::numeric_limits<double>::max();
  // Appended piece by piece: GCC 12 warns (-Wrestrict, falsely) on "literal" + std::string&&.
  std::string text;
  if (lo == -big && hi == big) {
    text = "any finite value";
  } else if (hi == big) {
    text.append(lo_open ? "> " : ">= ").append(FormatNumber(lo));
  } else if (lo == -big) {
    text.append(hi_open ? "< " : "<= ").append(FormatNumber(hi));
  } else {
    text.append(lo_open ? "(" : "[").append(FormatNumber(lo)).append(", ").append(FormatNumber(hi)).append(hi_open ? ")" : "]");
  }
  if (!unit.empty()) text.append(" ").append(unit);
  return text;
}

Range AtLeast(double lo, const std::string& unit) {
  Range r;
  r.lo = lo;
  r.unit = unit;
  return r;
}

Range Positive(double hi, const std::string& unit) {
  Range r;
  r.lo = 0;
  r.lo_open = true;
  r.hi = hi;
  r.unit = unit;
  return r;
}

Range Within(double lo, double hi, const std::string& unit) {
  Range r;
  r.lo = lo;
  r.hi = hi;
  r.unit = unit;
  return r;
}

double CheckRange(double value, const Range& range, const std::string& file, const std::string& field) {
  if (!range.Contains(value)) {
    throw ConfigError(file, field, "expected a finite number in " + range.Describe() + ", got " + FormatNumber(value));
  }
  return value;
}

}  // namespace birdseye::util
