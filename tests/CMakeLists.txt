# Tests across modules, each added only with the roles whose targets it uses or runs.

# The layering: a node-only configure (packages of other roles hidden) and the built programs'
# links. Script tests through cmake -P.
add_test(NAME tests/node_only_configure COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
  -DWORK_DIR=${PROJECT_BINARY_DIR}/node_only_configure -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake/node_only_configure.cmake)
set_tests_properties(tests/node_only_configure PROPERTIES LABELS unit TIMEOUT 300)
if(BIRDSEYE_BUILD_NODE AND BIRDSEYE_BUILD_AGGREGATOR)
  set(_plugin "")
  if(BIRDSEYE_BUILD_TOOLS)
    set(_plugin $<TARGET_FILE:birdseye-source-sim>)
  endif()
  add_test(NAME tests/link_check COMMAND ${CMAKE_COMMAND}
    "-DNO_APRILTAG=$<TARGET_FILE:birdseye-aggregator>\\;$<TARGET_FILE:birdseye-eval>\\;$<TARGET_FILE:birdseye-log>"
    -DNODE=$<TARGET_FILE:birdseye-node> -DPLUGIN=${_plugin} -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake/link_check.cmake)
  set_tests_properties(tests/link_check PROPERTIES LABELS unit TIMEOUT 60)
endif()

if(BIRDSEYE_BUILD_TOOLS)
  birdseye_add_test(tests/sim_exactness_test SOURCES sim_exactness_test.cc scene_scoring.cc
    DEPS birdseye_sim birdseye_pipeline LABELS golden)
  birdseye_add_test(tests/real_data_test SOURCES real_data_test.cc scene_scoring.cc real_data.cc
    DEPS birdseye_calib birdseye_sim birdseye_pipeline opencv_imgcodecs nlohmann_json::nlohmann_json LABELS golden)
  birdseye_add_test(tests/full_chain_test SOURCES full_chain_test.cc scene_scoring.cc
    DEPS birdseye_calib birdseye_sim birdseye_pipeline LABELS golden)
  birdseye_add_test(tests/survey_test SOURCES survey_test.cc DEPS birdseye_calib birdseye_sim LABELS golden)
endif()
if(BIRDSEYE_BUILD_DEMO)
  birdseye_add_test(tests/cli_test SOURCES cli_test.cc shell.cc
    DEPS birdseye_util nlohmann_json::nlohmann_json opencv_imgcodecs opencv_core LABELS e2e)
  add_dependencies(tests_cli_test birdseye-node birdseye-source-sim birdseye-calib birdseye-sim birdseye-demo birdseye-log birdseye-fleet)
  birdseye_add_test(tests/loopback_test SOURCES loopback_test.cc shell.cc
    DEPS birdseye_wire birdseye_sim cppzmq nlohmann_json::nlohmann_json LABELS e2e)
  add_dependencies(tests_loopback_test birdseye-demo birdseye-node birdseye-source-sim birdseye-aggregator birdseye-log
    birdseye-belief birdseye-eval)
  set_tests_properties(tests/loopback_test PROPERTIES RUN_SERIAL TRUE)
  birdseye_add_test(tests/eval_test SOURCES eval_test.cc shell.cc DEPS birdseye_util nlohmann_json::nlohmann_json LABELS e2e)
  add_dependencies(tests_eval_test birdseye-sim birdseye-node birdseye-source-sim birdseye-eval birdseye-plan)
  birdseye_add_test(tests/metrics_test SOURCES metrics_test.cc shell.cc
    DEPS birdseye_metrics_testing birdseye_util cppzmq LABELS e2e)
  add_dependencies(tests_metrics_test birdseye-demo birdseye-node birdseye-source-sim birdseye-aggregator)
  birdseye_add_test(tests/service_test SOURCES service_test.cc shell.cc
    DEPS birdseye_util birdseye_record birdseye_wire nlohmann_json::nlohmann_json LABELS e2e)
  foreach(program birdseye-node birdseye-source-sim birdseye-aggregator birdseye-belief birdseye-log birdseye-calib
          birdseye-sim birdseye-demo birdseye-eval birdseye-plan birdseye-viewer birdseye-fleet birdseye-keys)
    if(TARGET ${program})
      add_dependencies(tests_service_test ${program})
    endif()
  endforeach()
  set_tests_properties(tests/service_test PROPERTIES RUN_SERIAL TRUE)
  birdseye_add_test(tests/fleet_test SOURCES fleet_test.cc shell.cc
    DEPS birdseye_sim birdseye_vision birdseye_field birdseye_util nlohmann_json::nlohmann_json LABELS e2e)
  add_dependencies(tests_fleet_test birdseye-fleet birdseye-node birdseye-source-sim birdseye-aggregator)
  set_tests_properties(tests/fleet_test PROPERTIES RUN_SERIAL TRUE)
  birdseye_add_test(tests/site_test SOURCES site_test.cc shell.cc
    DEPS birdseye_sim birdseye_vision birdseye_wire birdseye_util cppzmq LABELS e2e)
  add_dependencies(tests_site_test birdseye-node birdseye-source-sim birdseye-aggregator)
  set_tests_properties(tests/site_test PROPERTIES RUN_SERIAL TRUE)
  birdseye_add_test(tests/security_test SOURCES security_test.cc shell.cc
    DEPS birdseye_net birdseye_sim birdseye_vision birdseye_field birdseye_wire birdseye_util cppzmq LABELS e2e)
  add_dependencies(tests_security_test birdseye-keys birdseye-node birdseye-source-sim birdseye-aggregator)
  set_tests_properties(tests/security_test PROPERTIES RUN_SERIAL TRUE)
  birdseye_add_test(tests/remote_calib_test SOURCES remote_calib_test.cc shell.cc
    DEPS birdseye_camera_client birdseye_sim birdseye_vision birdseye_field birdseye_util LABELS e2e)
  add_dependencies(tests_remote_calib_test birdseye-node birdseye-source-sim birdseye-calib birdseye-sim)
  birdseye_add_test(tests/remote_capture_test SOURCES remote_capture_test.cc shell.cc
    DEPS birdseye_sim birdseye_geometry birdseye_util opencv_imgcodecs LABELS e2e)
  add_dependencies(tests_remote_capture_test birdseye-node birdseye-calib)
  set_tests_properties(tests/remote_capture_test PROPERTIES RUN_SERIAL TRUE)
  # The network fault test: nodes and aggregator in two network namespaces, BPF loss on the veth,
  # the delay proxy between (skips where namespaces or tc bpf are not permitted); ~70 s.
  add_executable(birdseye-netfault-proxy netfault/delay_proxy.cc)
  target_link_libraries(birdseye-netfault-proxy PRIVATE birdseye_util CLI11::CLI11)
  birdseye_add_test(tests/netfault_test SOURCES netfault_test.cc shell.cc
    DEPS birdseye_demo birdseye_record birdseye_wire birdseye_sim birdseye_vision birdseye_field birdseye_util LABELS e2e TIMEOUT 400)
  add_dependencies(tests_netfault_test birdseye-node birdseye-source-sim birdseye-aggregator birdseye-netfault-proxy)
  set_tests_properties(tests/netfault_test PROPERTIES RUN_SERIAL TRUE)
  # Malformed files of every kind through the programs that read them (about 400 runs).
  birdseye_add_test(tests/bad_input_test SOURCES bad_input_test.cc shell.cc
    DEPS birdseye_util opencv_imgcodecs opencv_core LABELS e2e)
  add_dependencies(tests_bad_input_test birdseye-node birdseye-source-sim birdseye-calib birdseye-eval)
endif()
# Camera moved: a bumped simulated zone through birdseye-node into the aggregator's core.
if(BIRDSEYE_BUILD_NODE AND BIRDSEYE_BUILD_AGGREGATOR AND BIRDSEYE_BUILD_TOOLS)
  birdseye_add_test(tests/camera_moved_test SOURCES camera_moved_test.cc shell.cc
    DEPS birdseye_node birdseye_sim birdseye_aggregator birdseye_wire birdseye_util cppzmq nlohmann_json::nlohmann_json LABELS e2e)
  if(BIRDSEYE_BUILD_TESTS)
    add_dependencies(tests_camera_moved_test birdseye-node birdseye-source-sim)
  endif()
endif()
birdseye_add_test(tests/mcap_compat_test SOURCES mcap_compat_test.cc
  DEPS birdseye_record birdseye_wire nlohmann_json::nlohmann_json LABELS e2e)
if(BIRDSEYE_BUILD_VIEWER)
  birdseye_add_test(tests/viewer_test SOURCES viewer_test.cc shell.cc
    DEPS birdseye_viewer birdseye_record birdseye_wire nlohmann_json::nlohmann_json opencv_imgcodecs LABELS e2e)
  add_dependencies(tests_viewer_test birdseye-viewer)
endif()
# The Debian packages from this build tree, unpacked into a scratch root and checked against the
# units and docs/install.md (cpack, dpkg-deb, systemd-analyze).
if(BIRDSEYE_BUILD_NODE AND BIRDSEYE_BUILD_AGGREGATOR)
  add_test(NAME packaging/package_test
    COMMAND bash ${PROJECT_SOURCE_DIR}/tests/packaging/package_test.sh ${PROJECT_BINARY_DIR}
    WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set_tests_properties(packaging/package_test PROPERTIES LABELS package TIMEOUT 600)
endif()
# deploy/install-deps.sh's per-role package lists (--list: nothing installed).
add_test(NAME packaging/install_deps_test COMMAND bash ${PROJECT_SOURCE_DIR}/tests/packaging/install_deps_test.sh)
set_tests_properties(packaging/install_deps_test PROPERTIES LABELS unit TIMEOUT 60)
