birdseye_add_library(birdseye_sim
  SOURCES renderer.cc scene.cc world.cc
  DEPS birdseye_field birdseye_vision opencv_imgproc opencv_aruco)
birdseye_add_library(birdseye_sweep SOURCES sweep.cc DEPS birdseye_sim birdseye_pipeline birdseye_report)
birdseye_add_test(sim/sweep_test SOURCES sweep_test.cc DEPS birdseye_sweep)
add_executable(birdseye-sim main.cc sim_tool.cc)
target_link_libraries(birdseye-sim PRIVATE birdseye_sim birdseye_sweep birdseye_report birdseye_pipeline CLI11::CLI11 nlohmann_json::nlohmann_json opencv_imgcodecs)
birdseye_add_test(sim/renderer_test SOURCES renderer_test.cc DEPS birdseye_sim birdseye_pipeline opencv_imgcodecs)
