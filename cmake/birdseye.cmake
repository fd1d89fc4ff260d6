# birdseye_add_library(NAME SOURCES ... DEPS ... PRIVATE_DEPS ...): a static library rooted at
# the repository include path, so headers are included as "core/geometry/camera_model.h". DEPS
# are PUBLIC (the library's headers include them); PRIVATE_DEPS are used by its .cc files only
# (still linked into the programs that use the library, as static libraries must be, but their
# include paths and compile flags stay out of the dependents').
function(birdseye_add_library name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS;PRIVATE_DEPS" ${ARGN})
  add_library(${name} STATIC ${ARG_SOURCES})
  target_include_directories(${name} PUBLIC ${PROJECT_SOURCE_DIR})
  target_link_libraries(${name} PUBLIC ${ARG_DEPS} PRIVATE ${ARG_PRIVATE_DEPS})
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

# Source plugins (node/source.h's SourcePluginV1) are built into this folder of the build tree,
# which the node searches last, and installed into LIBDIR/birdseye.
# Packages turn the build-tree search off (deploy/build-packages.sh), so an installed node never
# looks in the folder of the machine that built it.
option(BIRDSEYE_PLUGIN_SEARCH_BUILD_TREE "birdseye-node also searches this build tree for source plugins" ON)
set(BIRDSEYE_PLUGIN_BUILD_DIR ${PROJECT_BINARY_DIR}/lib/birdseye)
set(BIRDSEYE_PLUGIN_BUILD_SEARCH_DIR "")
if(BIRDSEYE_PLUGIN_SEARCH_BUILD_TREE)
  set(BIRDSEYE_PLUGIN_BUILD_SEARCH_DIR ${BIRDSEYE_PLUGIN_BUILD_DIR})
endif()
set(BIRDSEYE_PLUGIN_INSTALL_DIR ${CMAKE_INSTALL_FULL_LIBDIR}/birdseye)
