birdseye_add_library(birdseye_util
  SOURCES logging.cc error.cc rate_limiter.cc lists.cc
  DEPS spdlog::spdlog yaml-cpp Threads::Threads)
birdseye_add_test(util/error_test SOURCES error_test.cc DEPS birdseye_util)
birdseye_add_test(util/lists_test SOURCES lists_test.cc DEPS birdseye_util)
