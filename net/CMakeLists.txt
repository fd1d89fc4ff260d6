# The network layer every program's sockets go through: CURVE key files, socket security
# (CurveZMQ, ZMQ_MAXMSGSIZE) and the aggregator's ZAP handler. core/ stays free of sockets.
birdseye_add_library(birdseye_net
  SOURCES keys.cc security.cc authorizer.cc
  DEPS cppzmq
  PRIVATE_DEPS birdseye_util CLI11::CLI11)
birdseye_add_test(net/keys_test SOURCES keys_test.cc DEPS birdseye_net birdseye_util)
birdseye_add_test(net/security_test SOURCES security_test.cc DEPS birdseye_net birdseye_util)
if(BIRDSEYE_BUILD_AGGREGATOR)
  add_executable(birdseye-keys keys_main.cc)
  target_link_libraries(birdseye-keys PRIVATE birdseye_net birdseye_util CLI11::CLI11)
endif()
