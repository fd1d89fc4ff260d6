birdseye_add_library(birdseye_plan SOURCES planner.cc default_model.cc DEPS birdseye_geometry
  PRIVATE_DEPS birdseye_report birdseye_util)
add_executable(birdseye-plan main.cc plan_tool.cc)
target_link_libraries(birdseye-plan PRIVATE birdseye_plan birdseye_util CLI11::CLI11)
birdseye_add_test(plan/planner_test SOURCES planner_test.cc DEPS birdseye_plan)
