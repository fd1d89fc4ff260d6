#pragma once
// The one logging facade over spdlog. Every binary calls InitLogging() once from main; code
// logs through the spdlog macros re-exported here. Plain lines on stderr, so a tool's results on
// stdout (reports, tables, JSON) stay clean for pipes, and systemd's journal keeps the lines as
// they are (it takes both streams).
#include <string>

#include <spdlog/spdlog.h>

// Without spdlog's usage requirements (link birdseye_util) this header compiles spdlog in
// header-only mode: a second logger registry that the program's InitLogging never configures.
#if !defined(SPDLOG_COMPILED_LIB)
#error "core/util/logging.h needs the target birdseye_util (spdlog::spdlog) among the target's deps"
#endif

namespace birdseye::util {

// Sets the global level from a name: trace, debug, info, warn, error, off. Throws
// std::invalid_argument naming the accepted values when the name is unknown.
void InitLogging(const std::string& level);

}  // namespace birdseye::util

#define BE_LOG_DEBUG(...) SPDLOG_DEBUG(__VA_ARGS__)
#define BE_LOG_INFO(...) SPDLOG_INFO(__VA_ARGS__)
#define BE_LOG_WARN(...) SPDLOG_WARN(__VA_ARGS__)
#define BE_LOG_ERROR(...) SPDLOG_ERROR(__VA_ARGS__)
