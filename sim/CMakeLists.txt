# The renderer draws ChArUco boards: OpenCV's aruco module (libopencv-contrib-dev), tools only.
find_package(OpenCV 4 REQUIRED COMPONENTS aruco)
birdseye_add_library(birdseye_sim
  SOURCES renderer.cc scene.cc world.cc
  DEPS birdseye_field birdseye_geometry opencv_core yaml-cpp
  PRIVATE_DEPS birdseye_vision birdseye_util opencv_imgproc opencv_imgcodecs opencv_aruco)
birdseye_add_library(birdseye_sweep SOURCES sweep.cc DEPS birdseye_sim birdseye_pipeline PRIVATE_DEPS birdseye_report birdseye_util)
birdseye_add_test(sim/sweep_test SOURCES sweep_test.cc DEPS birdseye_sweep)
add_executable(birdseye-sim main.cc sim_tool.cc)
target_link_libraries(birdseye-sim PRIVATE birdseye_util birdseye_sim birdseye_sweep birdseye_report birdseye_pipeline CLI11::CLI11 nlohmann_json::nlohmann_json opencv_imgcodecs)
birdseye_add_test(sim/scene_test SOURCES scene_test.cc DEPS birdseye_sim birdseye_util)
# The real-camera effects against exact truth take ~40 s (rolling shutter and blur render every
# row at its own instants): golden, not unit.
birdseye_add_test(sim/renderer_test SOURCES renderer_test.cc DEPS birdseye_sim birdseye_pipeline opencv_imgcodecs LABELS golden)
if(BIRDSEYE_BUILD_BENCHMARKS)
  # The real-camera effects' rendering cost against the ideal camera (renderer_benchmark.cc).
  add_executable(sim_renderer_benchmark renderer_benchmark.cc)
  target_link_libraries(sim_renderer_benchmark PRIVATE birdseye_sim birdseye_util)
endif()

# The node's sim: source as a plugin (node/source.h SourcePluginV1), so that birdseye-node does
# not link the renderer: birdseye-source-sim.so in the build tree's plugin folder, where the
# node finds it. It exports only its entry point (the static libraries' symbols stay local).
if(BIRDSEYE_BUILD_NODE)
  add_library(birdseye-source-sim MODULE sim_source.cc)
  set_target_properties(birdseye-source-sim PROPERTIES PREFIX "" OUTPUT_NAME birdseye-source-sim
    LIBRARY_OUTPUT_DIRECTORY ${BIRDSEYE_PLUGIN_BUILD_DIR} CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
  # birdseye_source_spec for ParseSimSettings; node/source.h's FrameSource is header-only, so
  # the plugin links none of the node (its pipeline, GStreamer, ZeroMQ).
  target_link_libraries(birdseye-source-sim PRIVATE birdseye_sim birdseye_source_spec birdseye_util)
  target_link_options(birdseye-source-sim PRIVATE -Wl,--exclude-libs,ALL -Wl,--no-undefined -Wl,--as-needed)
  birdseye_add_test(sim/sim_source_test SOURCES sim_source_test.cc DEPS birdseye_node birdseye_sim birdseye_util)
  if(BIRDSEYE_BUILD_TESTS)
    add_dependencies(sim_sim_source_test birdseye-source-sim)
  endif()
endif()
