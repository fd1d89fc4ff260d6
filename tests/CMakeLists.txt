birdseye_add_test(tests/sim_exactness_test SOURCES sim_exactness_test.cc scene_scoring.cc
  DEPS birdseye_sim birdseye_pipeline LABELS golden)
birdseye_add_test(tests/real_data_test SOURCES real_data_test.cc scene_scoring.cc real_data.cc
  DEPS birdseye_calib birdseye_sim birdseye_pipeline opencv_imgcodecs nlohmann_json::nlohmann_json LABELS golden)
birdseye_add_test(tests/full_chain_test SOURCES full_chain_test.cc scene_scoring.cc
  DEPS birdseye_calib birdseye_sim birdseye_pipeline LABELS golden)
birdseye_add_test(tests/cli_test SOURCES cli_test.cc shell.cc
  DEPS birdseye_util nlohmann_json::nlohmann_json opencv_imgcodecs opencv_core LABELS e2e)
add_dependencies(tests_cli_test birdseye-node birdseye-calib birdseye-sim birdseye-demo)
birdseye_add_test(tests/mcap_compat_test SOURCES mcap_compat_test.cc
  DEPS birdseye_record birdseye_wire nlohmann_json::nlohmann_json LABELS e2e)
birdseye_add_test(tests/loopback_test SOURCES loopback_test.cc
  DEPS birdseye_wire birdseye_sim cppzmq nlohmann_json::nlohmann_json LABELS e2e)
add_dependencies(tests_loopback_test birdseye-demo birdseye-node birdseye-aggregator birdseye-log birdseye-belief birdseye-eval)
set_tests_properties(tests/loopback_test PROPERTIES RUN_SERIAL TRUE)
birdseye_add_test(tests/viewer_test SOURCES viewer_test.cc shell.cc
  DEPS birdseye_viewer birdseye_record birdseye_wire nlohmann_json::nlohmann_json opencv_imgcodecs LABELS e2e)
add_dependencies(tests_viewer_test birdseye-viewer)
birdseye_add_test(tests/eval_test SOURCES eval_test.cc shell.cc DEPS birdseye_util nlohmann_json::nlohmann_json LABELS e2e)
add_dependencies(tests_eval_test birdseye-sim birdseye-node birdseye-eval birdseye-plan)
birdseye_add_test(tests/service_test SOURCES service_test.cc shell.cc
  DEPS birdseye_util birdseye_record birdseye_wire nlohmann_json::nlohmann_json LABELS e2e)
foreach(program birdseye-node birdseye-aggregator birdseye-belief birdseye-log birdseye-calib birdseye-sim birdseye-demo
        birdseye-eval birdseye-plan birdseye-viewer)
  if(TARGET ${program})
    add_dependencies(tests_service_test ${program})
  endif()
endforeach()
set_tests_properties(tests/service_test PROPERTIES RUN_SERIAL TRUE)
