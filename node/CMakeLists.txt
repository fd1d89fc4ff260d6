birdseye_add_library(birdseye_node
  SOURCES source.cc latest_frame.cc frame_message.cc jsonl_writer.cc clock_estimator.cc aggregator_link.cc node_run.cc
  DEPS birdseye_pipeline birdseye_wire cppzmq birdseye_sim opencv_videoio opencv_imgcodecs nlohmann_json::nlohmann_json)
add_executable(birdseye-node main.cc)
target_link_libraries(birdseye-node PRIVATE birdseye_node CLI11::CLI11)
birdseye_add_test(node/source_test SOURCES source_test.cc DEPS birdseye_node)
birdseye_add_test(node/clock_estimator_test SOURCES clock_estimator_test.cc DEPS birdseye_node)
birdseye_add_test(node/aggregator_link_test SOURCES aggregator_link_test.cc DEPS birdseye_node)
if(BIRDSEYE_BUILD_BENCHMARKS)
  add_executable(node_benchmark node_benchmark.cc)
  target_link_libraries(node_benchmark PRIVATE birdseye_node benchmark::benchmark apriltag::apriltag)
endif()
birdseye_add_test(node/node_run_test SOURCES node_run_test.cc DEPS birdseye_node)
