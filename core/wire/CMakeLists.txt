birdseye_add_library(birdseye_wire SOURCES wire.cc foxglove.cc schemas.cc DEPS birdseye_messages birdseye_field
  PRIVATE_DEPS birdseye_proto)
birdseye_add_test(wire/wire_test SOURCES wire_test.cc DEPS birdseye_wire birdseye_proto)
birdseye_add_test(wire/foxglove_test SOURCES foxglove_test.cc DEPS birdseye_wire birdseye_proto)
birdseye_add_test(wire/schemas_test SOURCES schemas_test.cc DEPS birdseye_wire)
