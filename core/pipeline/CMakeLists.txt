birdseye_add_library(birdseye_pipeline
  SOURCES zone_pipeline.cc
  DEPS birdseye_vision)
