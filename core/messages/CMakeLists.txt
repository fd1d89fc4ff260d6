birdseye_add_library(birdseye_messages SOURCES messages.cc belief_files.cc DEPS birdseye_geometry Eigen3::Eigen
  PRIVATE_DEPS birdseye_util)
birdseye_add_test(messages/belief_files_test SOURCES belief_files_test.cc DEPS birdseye_messages)
birdseye_add_test(messages/messages_test SOURCES messages_test.cc DEPS birdseye_messages)
