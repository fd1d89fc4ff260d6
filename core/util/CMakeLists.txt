birdseye_add_library(birdseye_util
  SOURCES logging.cc config_error.cc yaml_fields.cc rate_limiter.cc number_lists.cc statistics.cc process.cc delimited.cc
  DEPS spdlog::spdlog yaml-cpp
  PRIVATE_DEPS Threads::Threads)
birdseye_add_test(util/yaml_fields_test SOURCES yaml_fields_test.cc DEPS birdseye_util)
birdseye_add_test(util/rate_limiter_test SOURCES rate_limiter_test.cc DEPS birdseye_util)
birdseye_add_test(util/number_lists_test SOURCES number_lists_test.cc DEPS birdseye_util)
birdseye_add_test(util/statistics_test SOURCES statistics_test.cc DEPS birdseye_util)
birdseye_add_test(util/process_test SOURCES process_test.cc DEPS birdseye_util)
birdseye_add_test(util/delimited_test SOURCES delimited_test.cc DEPS birdseye_util)
