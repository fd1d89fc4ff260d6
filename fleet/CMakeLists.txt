# birdseye-fleet: the pure table and verdict (fleet.cc, unit tested without sockets), the
# listener that feeds it (status_command.cc) and the thin main.
birdseye_add_library(birdseye_fleet SOURCES fleet.cc DEPS birdseye_messages
  PRIVATE_DEPS birdseye_report birdseye_util nlohmann_json::nlohmann_json)
birdseye_add_library(birdseye_fleet_status SOURCES status_command.cc DEPS birdseye_fleet birdseye_net
  PRIVATE_DEPS birdseye_wire birdseye_service birdseye_util cppzmq)
birdseye_add_test(fleet/fleet_test SOURCES fleet_test.cc DEPS birdseye_fleet_status nlohmann_json::nlohmann_json)
add_executable(birdseye-fleet main.cc)
target_link_libraries(birdseye-fleet PRIVATE birdseye_fleet_status birdseye_util CLI11::CLI11)
