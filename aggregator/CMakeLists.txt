birdseye_add_library(birdseye_aggregator
  SOURCES tracker.cc aggregator.cc field_events.cc
  DEPS birdseye_messages birdseye_field birdseye_geometry)
birdseye_add_test(aggregator/tracker_test SOURCES tracker_test.cc DEPS birdseye_aggregator)
birdseye_add_test(aggregator/aggregator_test SOURCES aggregator_test.cc DEPS birdseye_aggregator)
birdseye_add_test(aggregator/field_events_test SOURCES field_events_test.cc DEPS birdseye_aggregator)
# The ingest router and the fusion flags: no sockets, so birdseye-log refuse links them too.
birdseye_add_library(birdseye_ingest
  SOURCES ingest_router.cc aggregator_flags.cc
  DEPS birdseye_aggregator birdseye_wire birdseye_record birdseye_util CLI11::CLI11)
birdseye_add_test(aggregator/ingest_router_test SOURCES ingest_router_test.cc DEPS birdseye_ingest)
birdseye_add_test(aggregator/aggregator_flags_test SOURCES aggregator_flags_test.cc DEPS birdseye_aggregator_app)
birdseye_add_library(birdseye_aggregator_app
  SOURCES app.cc
  DEPS birdseye_ingest birdseye_service cppzmq)
add_executable(birdseye-aggregator main.cc)
target_link_libraries(birdseye-aggregator PRIVATE birdseye_aggregator_app CLI11::CLI11)
if(BIRDSEYE_BUILD_BENCHMARKS)
  add_executable(aggregator_benchmark aggregator_benchmark.cc)
  target_link_libraries(aggregator_benchmark PRIVATE birdseye_aggregator_app benchmark::benchmark)
endif()
birdseye_add_library(birdseye_belief_client
  SOURCES belief_client.cc
  DEPS birdseye_wire cppzmq)
birdseye_add_test(aggregator/belief_client_test SOURCES belief_client_test.cc DEPS birdseye_belief_client)
add_executable(birdseye-belief belief_main.cc)
target_link_libraries(birdseye-belief PRIVATE birdseye_belief_client CLI11::CLI11)
