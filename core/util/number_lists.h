#pragma once
// Comma-separated lists on command lines ("100,101,102", "0.16,0.13"). Throws ConfigError
// naming the option and the item that is not a number.
#include <string>
#include <vector>

namespace birdseye::util {

std::vector<double> ParseNumberList(const std::string& option, const std::string& list);
std::vector<int> ParseIntList(const std::string& option, const std::string& list);

}  // namespace birdseye::util
