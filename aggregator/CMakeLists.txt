birdseye_add_library(birdseye_aggregator
  SOURCES tracker.cc aggregator.cc field_events.cc limits.cc
  DEPS birdseye_messages birdseye_field
  PRIVATE_DEPS birdseye_geometry birdseye_util)
birdseye_add_test(aggregator/tracker_test SOURCES tracker_test.cc DEPS birdseye_aggregator)
birdseye_add_test(aggregator/aggregator_test SOURCES aggregator_test.cc DEPS birdseye_aggregator)
birdseye_add_test(aggregator/camera_moved_test SOURCES camera_moved_test.cc DEPS birdseye_aggregator)
birdseye_add_test(aggregator/field_events_test SOURCES field_events_test.cc DEPS birdseye_aggregator)
birdseye_add_test(aggregator/limits_test SOURCES limits_test.cc DEPS birdseye_aggregator)
# The ingest router and the fusion flags: no sockets, so birdseye-log refuse links them too.
birdseye_add_library(birdseye_ingest
  SOURCES ingest_router.cc access.cc aggregator_flags.cc
  DEPS birdseye_aggregator birdseye_wire birdseye_util
  PRIVATE_DEPS birdseye_record CLI11::CLI11)
birdseye_add_test(aggregator/ingest_router_test SOURCES ingest_router_test.cc DEPS birdseye_ingest)
birdseye_add_test(aggregator/access_test SOURCES access_test.cc DEPS birdseye_ingest)
birdseye_add_test(aggregator/aggregator_flags_test SOURCES aggregator_flags_test.cc DEPS birdseye_aggregator_app)
# Metrics: the exposition text (pure) and its HTTP server (civetweb, linked into the app only).
# Debian's civetweb CMake config also imports /usr/bin/civetweb (another package), so the header
# and the C library are found directly.
find_path(CIVETWEB_INCLUDE_DIR civetweb.h REQUIRED)
find_library(CIVETWEB_LIBRARY civetweb REQUIRED)
birdseye_add_library(birdseye_aggregator_metrics
  SOURCES metrics.cc
  DEPS birdseye_ingest)
if(BIRDSEYE_BUILD_TESTS)
  birdseye_add_library(birdseye_metrics_testing SOURCES metrics_testing.cc DEPS)
endif()
birdseye_add_test(aggregator/metrics_test SOURCES metrics_test.cc DEPS birdseye_aggregator_metrics birdseye_metrics_testing)
birdseye_add_library(birdseye_aggregator_app
  SOURCES app.cc metrics_server.cc site_server.cc
  DEPS birdseye_ingest birdseye_net
  PRIVATE_DEPS birdseye_service birdseye_aggregator_metrics birdseye_record birdseye_wire birdseye_util birdseye_vision cppzmq)
target_include_directories(birdseye_aggregator_app PRIVATE ${CIVETWEB_INCLUDE_DIR})
target_link_libraries(birdseye_aggregator_app PRIVATE ${CIVETWEB_LIBRARY})
birdseye_add_test(aggregator/metrics_server_test SOURCES metrics_server_test.cc
  DEPS birdseye_aggregator_app birdseye_aggregator_metrics birdseye_metrics_testing)
birdseye_add_test(aggregator/site_server_test SOURCES site_server_test.cc DEPS birdseye_aggregator_app birdseye_vision birdseye_wire cppzmq)
add_executable(birdseye-aggregator main.cc)
target_link_libraries(birdseye-aggregator PRIVATE birdseye_aggregator_app birdseye_service CLI11::CLI11)
# The site server loads zone files (birdseye_vision's zone.cc) but needs none of libapriltag,
# which that library brings onto the link line: link only what is used (tests/link_check).
target_link_options(birdseye-aggregator PRIVATE -Wl,--as-needed)
if(BIRDSEYE_BUILD_BENCHMARKS)
  add_executable(aggregator_benchmark aggregator_benchmark.cc)
  target_link_libraries(aggregator_benchmark PRIVATE birdseye_aggregator_app benchmark::benchmark)
endif()
birdseye_add_library(birdseye_belief_client
  SOURCES belief_client.cc
  DEPS birdseye_messages birdseye_net
  PRIVATE_DEPS birdseye_wire birdseye_util cppzmq)
birdseye_add_test(aggregator/belief_client_test SOURCES belief_client_test.cc DEPS birdseye_belief_client)
add_executable(birdseye-belief belief_main.cc)
target_link_libraries(birdseye-belief PRIVATE birdseye_belief_client birdseye_util CLI11::CLI11)
