birdseye_add_library(birdseye_field
  SOURCES field_layout.cc
  DEPS birdseye_geometry yaml-cpp)
birdseye_add_test(field/field_layout_test SOURCES field_layout_test.cc DEPS birdseye_field)
