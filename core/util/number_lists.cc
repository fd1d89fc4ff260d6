#include "core/util/number_lists.h"

#include <cmath>
#include <sstream>

#include "core/util/config_error.h"

namespace birdseye::util {

namespace {
template <typename T, typename Parse>
std::vector<T> ParseList(const std::string& option, const std::string& list, const char* what, Parse parse) {
  std::vector<T> out;
  std::stringstream s(list);
  for (std::string item; std::getline(s, item, ',');) {
    try {
      size_t used = 0;
      const T v = parse(item, &used);
      if (used != item.size()) throw std::invalid_argument("");
      out.push_back(v);
    } catch (const std::exception&) {
      throw ConfigError(option, list, std::string("expected ") + what + " separated by commas, got '" + item + "'");
    }
  }
  if (out.empty()) throw ConfigError(option, list, std::string("expected ") + what + " separated by commas");
  return out;
}
}  // namespace

std::vector<double> ParseNumberList(const std::string& option, const std::string& list) {
  return ParseList<double>(option, list, "numbers", [](const std::string& s, size_t* used) {
    const double v = std::stod(s, used);
    if (!std::isfinite(v)) throw std::invalid_argument("");
    return v;
  });
}

std::vector<int> ParseIntList(const std::string& option, const std::string& list) {
  return ParseList<int>(option, list, "whole numbers", [](const std::string& s, size_t* used) { return std::stoi(s, used); });
}

}  // namespace birdseye::util
