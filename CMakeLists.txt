cmake_minimum_required(VERSION 3.22)
project(birdseye VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
add_compile_options(-Wall -Wextra -Wno-unused-parameter)

option(BIRDSEYE_BUILD_TESTS "Build unit, golden and end-to-end tests" ON)
option(BIRDSEYE_BUILD_BENCHMARKS "Build benchmarks (Google Benchmark)" ON)

# Every dependency is a Debian 12 package (see deploy/install-deps.sh).
find_package(apriltag REQUIRED)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs calib3d videoio aruco)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(CLI11 REQUIRED)
find_package(spdlog REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(Threads REQUIRED)

include(cmake/birdseye.cmake)

if(BIRDSEYE_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
endif()
if(BIRDSEYE_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
endif()

# Libraries bottom to top: util -> geometry -> field -> vision -> pipeline; sim (renderer) on
# core; the apps (node, calib) on top.
find_package(Protobuf REQUIRED)
find_package(cppzmq REQUIRED)

add_subdirectory(proto)
add_subdirectory(core)
add_subdirectory(sim)
add_subdirectory(node)
add_subdirectory(calib)
add_subdirectory(aggregator)
add_subdirectory(demo)
add_subdirectory(logtool)
add_subdirectory(viewer)
add_subdirectory(eval)
add_subdirectory(plan)
if(BIRDSEYE_BUILD_TESTS)
  add_subdirectory(tests)
endif()
