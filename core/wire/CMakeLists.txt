birdseye_add_library(birdseye_wire SOURCES wire.cc DEPS birdseye_messages birdseye_field birdseye_proto)
birdseye_add_test(wire/wire_test SOURCES wire_test.cc DEPS birdseye_wire)
