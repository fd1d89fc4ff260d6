cmake_minimum_required(VERSION 3.22)
project(birdseye VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
# Static libraries go into the sim: source plugin (a MODULE library) too.
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
add_compile_options(-Wall -Wextra -Wno-unused-parameter)

# Sanitizers on every target (a separate build dir; tests/sanitize/run.sh):
#   -DBIRDSEYE_SANITIZE=address,undefined. Findings abort (no recovery), so a test that trips one fails.
set(BIRDSEYE_SANITIZE "" CACHE STRING "Sanitizers for every target's compile and link, e.g. address,undefined")
if(BIRDSEYE_SANITIZE)
  add_compile_options(-fsanitize=${BIRDSEYE_SANITIZE} -fno-sanitize-recover=all -fno-omit-frame-pointer -g1)
  add_link_options(-fsanitize=${BIRDSEYE_SANITIZE})
endif()
# libFuzzer targets (tests/fuzz/, tests/fuzz/run.sh): clang only, a separate build dir configured
# with CC=clang-14 CXX=clang++-14; every library is instrumented, the fuzz targets link libFuzzer.
option(BIRDSEYE_BUILD_FUZZ "Build the libFuzzer targets of tests/fuzz (needs clang)" OFF)
if(BIRDSEYE_BUILD_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "BIRDSEYE_BUILD_FUZZ needs clang: configure with CC=clang-14 CXX=clang++-14")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer -g1)
  add_link_options(-fsanitize=address,undefined)
endif()

# Build roles: a Raspberry Pi builds only what it runs.
#   role (option)                 targets                                        needs beyond core
#   (always)                      proto, core/* libraries                        apriltag, OpenCV core/imgproc/
#                                                                                imgcodecs/calib3d/videoio, Eigen,
#                                                                                yaml-cpp, spdlog, protobuf,
#                                                                                zstd, lz4, libsystemd
#   BIRDSEYE_BUILD_NODE           birdseye-node                                  cppzmq, GStreamer (app, video)
#   BIRDSEYE_BUILD_AGGREGATOR     birdseye-aggregator, -log, -eval, -belief,     cppzmq, civetweb
#                                 -fleet
#   BIRDSEYE_BUILD_VIEWER         birdseye-viewer                                glfw, OpenGL, imgui
#   BIRDSEYE_BUILD_TOOLS          birdseye-calib, -sim, -plan, -demo (with the   OpenCV aruco (contrib)
#                                 node and aggregator roles), birdseye-source-sim.so (the sim: plugin)
#   BIRDSEYE_BUILD_TESTS          the tests of the roles built; e2e tests need   GoogleTest (+ nodejs/npm for
#                                 the programs they run                          the MCAP reader tests)
#   BIRDSEYE_BUILD_BENCHMARKS     the benchmarks of the roles built               Google Benchmark
# Node only (a Pi): -DBIRDSEYE_BUILD_AGGREGATOR=OFF -DBIRDSEYE_BUILD_VIEWER=OFF
#   -DBIRDSEYE_BUILD_TOOLS=OFF -DBIRDSEYE_BUILD_BENCHMARKS=OFF
option(BIRDSEYE_BUILD_NODE "Build birdseye-node" ON)
option(BIRDSEYE_BUILD_AGGREGATOR "Build birdseye-aggregator, birdseye-log, birdseye-eval, birdseye-belief" ON)
option(BIRDSEYE_BUILD_VIEWER "Build birdseye-viewer (GLFW, OpenGL, Dear ImGui)" ON)
option(BIRDSEYE_BUILD_TOOLS "Build birdseye-calib, birdseye-sim, birdseye-plan, birdseye-demo and the sim: source plugin" ON)
option(BIRDSEYE_BUILD_TESTS "Build unit, golden and end-to-end tests" ON)
option(BIRDSEYE_BUILD_BENCHMARKS "Build benchmarks (Google Benchmark)" ON)

include(GNUInstallDirs)

# Every dependency is a Debian 12 package (see deploy/install-deps.sh). What every role needs is
# found here; what one role needs is found in its directory (aruco in calib/ and sim/, GLFW,
# OpenGL and ImGui in viewer/, GoogleTest and Google Benchmark with the tests and benchmarks).
find_package(apriltag REQUIRED)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs calib3d videoio)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(CLI11 REQUIRED)
find_package(spdlog REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(Threads REQUIRED)
find_package(Protobuf REQUIRED)
find_package(cppzmq REQUIRED)

include(cmake/birdseye.cmake)

if(BIRDSEYE_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
endif()
if(BIRDSEYE_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
endif()

# The demo runs the node and the aggregator: it is built with the tools when both are.
set(BIRDSEYE_BUILD_DEMO OFF)
if(BIRDSEYE_BUILD_TOOLS AND BIRDSEYE_BUILD_NODE AND BIRDSEYE_BUILD_AGGREGATOR)
  set(BIRDSEYE_BUILD_DEMO ON)
endif()

# Libraries bottom to top: util -> geometry -> field -> vision -> pipeline; messages -> wire;
# record; report. The apps on top; sim (renderer) on core, its plugin on the node's source ABI.
add_subdirectory(proto)
add_subdirectory(core)
# Sockets' security (CURVE keys, ZMQ_MAXMSGSIZE, the ZAP handler): every program that talks ZeroMQ.
add_subdirectory(net)
# The camera service's client (birdseye-node --serve): the node, the calib tools and the viewer.
if(BIRDSEYE_BUILD_NODE OR BIRDSEYE_BUILD_TOOLS OR BIRDSEYE_BUILD_VIEWER)
  add_subdirectory(remote)
endif()
if(BIRDSEYE_BUILD_NODE)
  add_subdirectory(node)
endif()
if(BIRDSEYE_BUILD_AGGREGATOR)
  add_subdirectory(aggregator)
  add_subdirectory(logtool)
  add_subdirectory(eval)
  add_subdirectory(fleet)
endif()
if(BIRDSEYE_BUILD_VIEWER)
  add_subdirectory(viewer)
endif()
if(BIRDSEYE_BUILD_TOOLS)
  add_subdirectory(sim)
  add_subdirectory(calib)
  add_subdirectory(plan)
endif()
if(BIRDSEYE_BUILD_DEMO)
  add_subdirectory(demo)
endif()
if(BIRDSEYE_BUILD_TESTS)
  add_subdirectory(tests)
endif()
if(BIRDSEYE_BUILD_TESTS OR BIRDSEYE_BUILD_FUZZ)
  add_subdirectory(tests/fuzz)
endif()

set(_birdseye_roles "")
foreach(role NODE AGGREGATOR VIEWER TOOLS DEMO TESTS BENCHMARKS)
  string(TOLOWER ${role} _name)
  if(BIRDSEYE_BUILD_${role})
    string(APPEND _birdseye_roles " ${_name}=ON")
  else()
    string(APPEND _birdseye_roles " ${_name}=OFF")
  endif()
endforeach()
message(STATUS "birdseye ${PROJECT_VERSION} roles:${_birdseye_roles}")
include(cmake/install.cmake)
