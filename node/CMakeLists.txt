find_package(PkgConfig REQUIRED)
pkg_check_modules(GSTREAMER REQUIRED IMPORTED_TARGET gstreamer-1.0 gstreamer-app-1.0 gstreamer-video-1.0)
# Source strings and their parameters, alone: the sim: plugin parses its settings with it and
# links none of the node's pipeline.
birdseye_add_library(birdseye_source_spec SOURCES source_spec.cc PRIVATE_DEPS birdseye_util)
birdseye_add_library(birdseye_node
  SOURCES source.cc frame_times.cc gst_source.cc reopening_source.cc latest_frame.cc frame_message.cc jsonl_writer.cc clock_estimator.cc aggregator_link.cc site_client.cc drift_monitor.cc camera_server.cc node_run.cc
  DEPS birdseye_source_spec birdseye_pipeline birdseye_wire birdseye_net cppzmq opencv_core
  PRIVATE_DEPS birdseye_camera_client birdseye_service birdseye_util opencv_videoio opencv_imgcodecs opencv_imgproc nlohmann_json::nlohmann_json ${CMAKE_DL_LIBS})
# GStreamer stays out of the node's headers: the gst: source's C API is private to it.
target_link_libraries(birdseye_node PRIVATE PkgConfig::GSTREAMER)
# Where OpenSource looks for source plugins (sim:) besides $BIRDSEYE_PLUGIN_DIR and ../lib/.
set_source_files_properties(source.cc PROPERTIES COMPILE_DEFINITIONS
  "BIRDSEYE_PLUGIN_INSTALL_DIR=\"${BIRDSEYE_PLUGIN_INSTALL_DIR}\";BIRDSEYE_PLUGIN_BUILD_DIR=\"${BIRDSEYE_PLUGIN_BUILD_SEARCH_DIR}\";BIRDSEYE_PLUGIN_MULTIARCH=\"${CMAKE_LIBRARY_ARCHITECTURE}\"")
add_executable(birdseye-node main.cc)
target_link_libraries(birdseye-node PRIVATE birdseye_node birdseye_util CLI11::CLI11)
birdseye_add_test(node/source_test SOURCES source_test.cc DEPS birdseye_node)
birdseye_add_test(node/frame_times_test SOURCES frame_times_test.cc DEPS birdseye_node)
birdseye_add_test(node/gst_source_test SOURCES gst_source_test.cc DEPS birdseye_node)
birdseye_add_test(node/reopening_source_test SOURCES reopening_source_test.cc DEPS birdseye_node)
birdseye_add_test(node/clock_estimator_test SOURCES clock_estimator_test.cc DEPS birdseye_node)
birdseye_add_test(node/aggregator_link_test SOURCES aggregator_link_test.cc DEPS birdseye_node)
birdseye_add_test(node/frame_message_test SOURCES frame_message_test.cc DEPS birdseye_node)
birdseye_add_test(node/jsonl_writer_test SOURCES jsonl_writer_test.cc DEPS birdseye_node)
birdseye_add_test(node/node_run_test SOURCES node_run_test.cc DEPS birdseye_node)
birdseye_add_test(node/site_client_test SOURCES site_client_test.cc DEPS birdseye_node)
birdseye_add_test(node/camera_server_test SOURCES camera_server_test.cc DEPS birdseye_node birdseye_camera_client opencv_imgcodecs)
# With the tools: the sim: plugin and the scene helpers (birdseye_sim) exist.
if(BIRDSEYE_BUILD_TOOLS)
  birdseye_add_test(node/drift_monitor_test SOURCES drift_monitor_test.cc DEPS birdseye_node birdseye_sim)
  birdseye_add_test(node/node_run_sim_test SOURCES node_run_sim_test.cc DEPS birdseye_node birdseye_sim nlohmann_json::nlohmann_json)
  if(BIRDSEYE_BUILD_TESTS)
    add_dependencies(node_node_run_sim_test birdseye-source-sim)
  endif()
  if(BIRDSEYE_BUILD_BENCHMARKS)
    add_executable(node_benchmark node_benchmark.cc)
    target_link_libraries(node_benchmark PRIVATE birdseye_node birdseye_sim benchmark::benchmark apriltag::apriltag)
    add_executable(node_camera_server_benchmark camera_server_benchmark.cc)
    target_link_libraries(node_camera_server_benchmark PRIVATE birdseye_node birdseye_camera_client birdseye_sim)
  endif()
endif()
