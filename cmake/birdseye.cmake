# birdseye_add_library(NAME SOURCES ... DEPS ...): a static library rooted at the repository
# include path, so headers are included as "core/geometry/camera_model.h".
function(birdseye_add_library name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  add_library(${name} STATIC ${ARG_SOURCES})
  target_include_directories(${name} PUBLIC ${PROJECT_SOURCE_DIR})
  target_link_libraries(${name} PUBLIC ${ARG_DEPS})
endfunction()

# birdseye_add_test(module/foo_test SOURCES foo_test.cc DEPS lib ... [LABELS unit|golden|e2e]): a
# GoogleTest binary registered with CTest under the name module/foo_test. Tests run from the
# repository root so that ../shared/data/real/ resolves as the data README says. Labels: `unit`
# (the default: one module, seconds; loopback sockets or a /bin/sh child at most), `golden` (accuracy against exact synthetic
# truth or the real data's reference files), `e2e` (the built programs run as processes);
# `ctest -L unit` is the fast loop.
function(birdseye_add_test name)
  if(NOT BIRDSEYE_BUILD_TESTS)
    return()
  endif()
  cmake_parse_arguments(ARG "" "TIMEOUT" "SOURCES;DEPS;LABELS" ${ARGN})
  string(REPLACE "/" "_" target ${name})
  add_executable(${target} ${ARG_SOURCES})
  target_link_libraries(${target} PRIVATE ${ARG_DEPS} GTest::gtest GTest::gtest_main)
  add_test(NAME ${name} COMMAND ${target} WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  if(NOT ARG_TIMEOUT)
    set(ARG_TIMEOUT 600)
  endif()
  set_tests_properties(${name} PROPERTIES TIMEOUT ${ARG_TIMEOUT}
    ENVIRONMENT "BIRDSEYE_BUILD_DIR=${PROJECT_BINARY_DIR}")
  if(NOT ARG_LABELS)
    set(ARG_LABELS unit)
  endif()
  set_tests_properties(${name} PROPERTIES LABELS "${ARG_LABELS}")
endfunction()
