# Fuzz targets, one per decoder or parser (fuzz_NAME.cc, a LLVMFuzzerTestOneInput each), with a
# seed corpus in corpus/NAME/. Each is built two ways:
#   - with -DBIRDSEYE_BUILD_FUZZ=ON (clang, a separate build dir: tests/fuzz/run.sh): fuzz_NAME,
#     linked with libFuzzer, ASan and UBSan;
#   - with the tests (any compiler): fuzz_NAME_replay, the target on replay_main.cc, registered as
#     the unit test fuzz/NAME_replay that runs the corpus and 500 deterministic mutations of each
#     file (the CI smoke; under tests/sanitize/run.sh it runs with the sanitizers too).
# birdseye_add_fuzz(NAME DEPS lib ...)
function(birdseye_add_fuzz name)
  cmake_parse_arguments(ARG "" "" "DEPS" ${ARGN})
  if(BIRDSEYE_BUILD_FUZZ)
    add_executable(fuzz_${name} fuzz_${name}.cc)
    target_link_libraries(fuzz_${name} PRIVATE ${ARG_DEPS})
    target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  endif()
  if(BIRDSEYE_BUILD_TESTS)
    add_executable(fuzz_${name}_replay fuzz_${name}.cc replay_main.cc)
    target_link_libraries(fuzz_${name}_replay PRIVATE ${ARG_DEPS})
    add_test(NAME fuzz/${name}_replay COMMAND fuzz_${name}_replay ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name}
      WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
    set_tests_properties(fuzz/${name}_replay PROPERTIES LABELS unit TIMEOUT 300)
  endif()
endfunction()

birdseye_add_fuzz(wire DEPS birdseye_wire)
birdseye_add_fuzz(mcap DEPS birdseye_record)
birdseye_add_fuzz(trajectory DEPS birdseye_geometry)
birdseye_add_fuzz(camera DEPS birdseye_geometry)
birdseye_add_fuzz(field DEPS birdseye_field)
birdseye_add_fuzz(zone DEPS birdseye_vision)
if(BIRDSEYE_BUILD_TOOLS)
  birdseye_add_fuzz(scene DEPS birdseye_sim)
  birdseye_add_fuzz(world DEPS birdseye_sim)
endif()
if(BIRDSEYE_BUILD_AGGREGATOR)
  birdseye_add_fuzz(positions DEPS birdseye_eval)
endif()
if(BIRDSEYE_BUILD_NODE)
  birdseye_add_fuzz(image DEPS birdseye_node)
endif()

# The generated seeds (see make_corpus.cc); not a test.
if(BIRDSEYE_BUILD_TESTS AND BIRDSEYE_BUILD_TOOLS)
  add_executable(fuzz_make_corpus make_corpus.cc)
  target_link_libraries(fuzz_make_corpus PRIVATE birdseye_wire birdseye_record birdseye_sim birdseye_geometry opencv_imgcodecs)
endif()
