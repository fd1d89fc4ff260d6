#include "core/util/logging.h"

#include <stdexcept>

#include <spdlog/sinks/stdout_sinks.h>

namespace birdseye::util {

void InitLogging(const std::string& level) {
  const auto parsed = spdlog::level::from_str(level);
  // from_str maps unknown names to "off"; only accept "off" when it was asked for.
  if (parsed == spdlog::level::off && level != "off") {
    throw std::invalid_argument("log level '" + level +
                                "': expected one of trace, debug, info, warn, error, off");
  }
  auto logger = spdlog::stderr_logger_mt("birdseye");
  logger->set_pattern("[%H:%M:%S.%e] [%^%l%$] %v");
  spdlog::set_default_logger(logger);
  spdlog::set_level(parsed);
}

}  // namespace birdseye::util
