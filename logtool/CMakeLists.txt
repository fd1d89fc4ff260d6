birdseye_add_library(birdseye_logtool SOURCES log_tool.cc refuse.cc DEPS birdseye_ingest
  PRIVATE_DEPS birdseye_record birdseye_wire birdseye_util birdseye_net cppzmq CLI11::CLI11)
add_executable(birdseye-log main.cc)
target_link_libraries(birdseye-log PRIVATE birdseye_logtool)
birdseye_add_test(logtool/log_tool_test SOURCES log_tool_test.cc DEPS birdseye_logtool)
birdseye_add_test(logtool/refuse_test SOURCES refuse_test.cc DEPS birdseye_logtool)
