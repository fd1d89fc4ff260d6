# tests/node_only_configure: configures the tree node-only into a scratch folder with the GUI
# packages hidden and checks that it succeeds, finds no viewer, aruco or benchmark packages, and
# defines no viewer or tools targets. Configure only, no build: seconds.
#   cmake -DSOURCE_DIR=... -DWORK_DIR=... -P node_only_configure.cmake
file(REMOVE_RECURSE ${WORK_DIR})
file(MAKE_DIRECTORY ${WORK_DIR})
execute_process(
  COMMAND ${CMAKE_COMMAND} -S ${SOURCE_DIR} -B ${WORK_DIR} --trace-expand --trace-redirect=${WORK_DIR}/trace.txt
    -DBIRDSEYE_BUILD_AGGREGATOR=OFF -DBIRDSEYE_BUILD_VIEWER=OFF -DBIRDSEYE_BUILD_TOOLS=OFF
    -DBIRDSEYE_BUILD_BENCHMARKS=OFF -DBIRDSEYE_BUILD_TESTS=ON
    -DCMAKE_DISABLE_FIND_PACKAGE_glfw3=ON -DCMAKE_DISABLE_FIND_PACKAGE_OpenGL=ON
    -DCMAKE_DISABLE_FIND_PACKAGE_benchmark=ON
  RESULT_VARIABLE status OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT status EQUAL 0)
  message(FATAL_ERROR "node-only configure failed (${status}):\n${out}\n${err}")
endif()
if(NOT out MATCHES "roles: node=ON aggregator=OFF viewer=OFF tools=OFF demo=OFF tests=ON benchmarks=OFF")
  message(FATAL_ERROR "no node-only roles summary in the configure output:\n${out}")
endif()
# No lookup of what only other roles need: OpenCV's aruco, ImGui, GLFW, OpenGL, Google Benchmark.
file(STRINGS ${WORK_DIR}/trace.txt lookups REGEX "find_(package|path|library)\\(")
foreach(line IN LISTS lookups)
  if(line MATCHES "aruco|imgui|IMGUI|glfw|OpenGL|benchmark|STB_LIB")
    message(FATAL_ERROR "node-only configure looks up another role's package: ${line}")
  endif()
endforeach()
# The targets it would build: the node's, none of the viewer's or the tools'.
execute_process(COMMAND ${CMAKE_COMMAND} --build ${WORK_DIR} --target help
  RESULT_VARIABLE status OUTPUT_VARIABLE targets ERROR_VARIABLE err)
if(NOT status EQUAL 0)
  message(FATAL_ERROR "cannot list the node-only targets: ${err}")
endif()
foreach(wanted birdseye-node node_source_test birdseye_node)
  if(NOT targets MATCHES "(^|[ \n])${wanted}([ \n]|$)")
    message(FATAL_ERROR "node-only configure has no target ${wanted}:\n${targets}")
  endif()
endforeach()
foreach(unwanted birdseye-viewer birdseye-calib birdseye-sim birdseye-plan birdseye-demo birdseye-source-sim
                 birdseye-aggregator birdseye-log birdseye-eval birdseye-belief birdseye_sim birdseye_imgui_backends
                 node_benchmark tests_loopback_test)
  if(targets MATCHES "(^|[ \n])${unwanted}([ \n]|$)")
    message(FATAL_ERROR "node-only configure defines ${unwanted}")
  endif()
endforeach()
file(REMOVE_RECURSE ${WORK_DIR})
