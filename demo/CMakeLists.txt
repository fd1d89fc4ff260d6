birdseye_add_library(birdseye_demo
  SOURCES demo.cc scoring.cc
  DEPS birdseye_sim birdseye_calib birdseye_wire birdseye_eval birdseye_belief_client cppzmq nlohmann_json::nlohmann_json opencv_imgcodecs)
add_executable(birdseye-demo main.cc)
target_link_libraries(birdseye-demo PRIVATE birdseye_demo CLI11::CLI11)
add_dependencies(birdseye-demo birdseye-node birdseye-aggregator birdseye-viewer)
birdseye_add_test(demo/scoring_test SOURCES scoring_test.cc DEPS birdseye_demo)
