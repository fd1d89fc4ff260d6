birdseye_add_library(birdseye_world SOURCES world.cc DEPS birdseye_pipeline)
