# The version header: regenerated on every build by the birdseye_version target, rewritten only
# when its text changes (a new commit, a change of dirtiness), so builds stay incremental.
set(BIRDSEYE_VERSION_DIR ${CMAKE_CURRENT_BINARY_DIR}/generated)
set(BIRDSEYE_VERSION_ARGS -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DVERSION=${PROJECT_VERSION}
  -DOUT=${BIRDSEYE_VERSION_DIR}/birdseye_version.h -P ${CMAKE_CURRENT_SOURCE_DIR}/version.cmake)
execute_process(COMMAND ${CMAKE_COMMAND} ${BIRDSEYE_VERSION_ARGS})
add_custom_target(birdseye_version COMMAND ${CMAKE_COMMAND} ${BIRDSEYE_VERSION_ARGS}
  BYPRODUCTS ${BIRDSEYE_VERSION_DIR}/birdseye_version.h VERBATIM)

birdseye_add_library(birdseye_util
  SOURCES logging.cc config_error.cc yaml_fields.cc image_header.cc rate_limiter.cc number_lists.cc statistics.cc process.cc delimited.cc version.cc
  DEPS spdlog::spdlog yaml-cpp
  PRIVATE_DEPS Threads::Threads)
add_dependencies(birdseye_util birdseye_version)
target_include_directories(birdseye_util PRIVATE ${BIRDSEYE_VERSION_DIR})

# sd_notify for the services (birdseye-node, birdseye-aggregator); only they link libsystemd.
find_package(PkgConfig REQUIRED)
pkg_check_modules(SYSTEMD REQUIRED IMPORTED_TARGET GLOBAL libsystemd)
birdseye_add_library(birdseye_service SOURCES service.cc DEPS birdseye_util PRIVATE_DEPS PkgConfig::SYSTEMD)

birdseye_add_test(util/yaml_fields_test SOURCES yaml_fields_test.cc DEPS birdseye_util)
birdseye_add_test(util/rate_limiter_test SOURCES rate_limiter_test.cc DEPS birdseye_util)
birdseye_add_test(util/number_lists_test SOURCES number_lists_test.cc DEPS birdseye_util)
birdseye_add_test(util/statistics_test SOURCES statistics_test.cc DEPS birdseye_util)
birdseye_add_test(util/process_test SOURCES process_test.cc DEPS birdseye_util)
birdseye_add_test(util/delimited_test SOURCES delimited_test.cc DEPS birdseye_util)
birdseye_add_test(util/image_header_test SOURCES image_header_test.cc DEPS birdseye_util)
birdseye_add_test(util/logging_test SOURCES logging_test.cc DEPS birdseye_util)
birdseye_add_test(util/version_test SOURCES version_test.cc DEPS birdseye_util)
birdseye_add_test(util/service_test SOURCES service_test.cc DEPS birdseye_service)
