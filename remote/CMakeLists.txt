# The client side of a node's camera service (birdseye-node --serve): no node code, so the calib
# tools and the viewer use it without linking the node.
birdseye_add_library(birdseye_camera_client
  SOURCES camera_client.cc
  DEPS birdseye_messages opencv_core
  PRIVATE_DEPS birdseye_wire birdseye_util birdseye_net cppzmq opencv_imgcodecs)
