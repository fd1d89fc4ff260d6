birdseye_add_library(birdseye_field
  SOURCES field_layout.cc
  DEPS birdseye_geometry
  PRIVATE_DEPS birdseye_util)
birdseye_add_test(field/field_layout_test SOURCES field_layout_test.cc DEPS birdseye_field)
