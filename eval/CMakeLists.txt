birdseye_add_library(birdseye_eval
  SOURCES selfloc.cc lanes.cc objects.cc inputs.cc static_eval.cc robustness.cc
  DEPS birdseye_field birdseye_geometry birdseye_messages birdseye_util
  PRIVATE_DEPS birdseye_record birdseye_wire birdseye_report nlohmann_json::nlohmann_json)
add_executable(birdseye-eval main.cc eval_tool.cc)
target_link_libraries(birdseye-eval PRIVATE birdseye_eval CLI11::CLI11)
birdseye_add_test(eval/selfloc_test SOURCES selfloc_test.cc DEPS birdseye_eval)
birdseye_add_test(eval/lanes_test SOURCES lanes_test.cc DEPS birdseye_eval)
birdseye_add_test(eval/objects_test SOURCES objects_test.cc DEPS birdseye_eval)
birdseye_add_test(eval/robustness_test SOURCES robustness_test.cc DEPS birdseye_eval)
