birdseye_add_library(birdseye_eval SOURCES trajectory.cc selfloc.cc DEPS birdseye_geometry CLI11::CLI11)
add_executable(birdseye-eval main.cc)
target_link_libraries(birdseye-eval PRIVATE birdseye_eval)
birdseye_add_test(eval/selfloc_test SOURCES selfloc_test.cc DEPS birdseye_eval)
