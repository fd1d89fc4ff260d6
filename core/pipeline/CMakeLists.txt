birdseye_add_library(birdseye_pipeline
  SOURCES zone_pipeline.cc capture_time.cc
  DEPS birdseye_vision)
birdseye_add_test(pipeline/capture_time_test SOURCES capture_time_test.cc DEPS birdseye_pipeline)
