birdseye_add_test(tests/sim_exactness_test SOURCES sim_exactness_test.cc test_util.cc
  DEPS birdseye_sim birdseye_pipeline)
