birdseye_add_library(birdseye_demo
  SOURCES demo.cc scoring.cc
  DEPS birdseye_sim birdseye_eval birdseye_field birdseye_messages nlohmann_json::nlohmann_json
  PRIVATE_DEPS birdseye_calib birdseye_record birdseye_wire birdseye_belief_client birdseye_net birdseye_vision birdseye_util cppzmq opencv_imgcodecs)
add_executable(birdseye-demo main.cc)
target_link_libraries(birdseye-demo PRIVATE birdseye_demo CLI11::CLI11)
# The programs it runs (the viewer when it is built), and the node's sim: plugin.
add_dependencies(birdseye-demo birdseye-node birdseye-source-sim birdseye-aggregator)
if(TARGET birdseye-viewer)
  add_dependencies(birdseye-demo birdseye-viewer)
endif()
birdseye_add_test(demo/scoring_test SOURCES scoring_test.cc DEPS birdseye_demo)
