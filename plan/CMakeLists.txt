birdseye_add_library(birdseye_plan SOURCES planner.cc default_model.cc DEPS birdseye_geometry birdseye_report)
add_executable(birdseye-plan main.cc plan_tool.cc)
target_link_libraries(birdseye-plan PRIVATE birdseye_plan CLI11::CLI11)
birdseye_add_test(plan/planner_test SOURCES planner_test.cc DEPS birdseye_plan)
