#pragma once
// A simulated polygon of several overlapping zones (a grid of cameras) sharing one world: floor
// tags under every camera, robots driving lanes across zone borders. Every node process builds
// the same World from the same options and renders its own camera, so all zones see one world.
#include <string>
#include <vector>

#include "sim/scene.h"

namespace birdseye::sim {

struct WorldOptions {
  int zones_x = 3, zones_y = 2;      // camera grid
  double zone_width = 2.0;           // floor each camera covers alone along x, m
  double overlap = 0.5;              // floor two neighbouring cameras share, m
  int width = 960, height = 540;     // image size, px
  double camera_height = 2.0;        // m
  double floor_tag_size = 0.12;      // m
  double robot_tag_size = 0.10;      // m
  int robots = 3;                    // r1..rN, heights 0.08..0.20 m
  double max_speed = 1.0;            // m/s
  double fps = 10;                   // camera frame rate, Hz
  uint32_t seed = 1;
  double readout_time_s = 0;         // every camera's rolling-shutter readout (file key readout_time), s, 0..1; 0: global shutter
  RenderOptions render;
  std::vector<CameraBump> bumps;     // cameras knocked mid-run (file key `bumps`, each naming its zone; scene.h)
  // False with *why when a field is out of range or a bump names no camera of the grid.
  bool Check(std::string* why) const;
};

struct WorldCamera {
  std::string name;                           // zone1..zoneN, row by row from the lower left
  geometry::CameraModel camera;               // true intrinsics
  geometry::Isometry3 polygon_from_camera;    // true mounting
};

struct World {
  WorldOptions options;
  field::FieldLayout layout;
  std::vector<WorldCamera> cameras;
};

// Floor tags: six under each camera (ids 0..6N-1, row by row), then two in the strip each pair of
// vertically neighbouring cameras shares (ids on from 6N, skipping the robots' 100.., where both
// views hold them whole), so
// every camera is tied to every other by shared tags. The layout also holds a line "finish" (x = width / 2, from y = 0 to length / 2, crossed by the
// lanes' bottom straights) and a region "corner" (the 1.2 m square at the origin) for events.
World MakeWorld(const WorldOptions& options);
// Robots at time t, s: each drives a lane (a rounded rectangle) spanning several zones.
std::vector<RobotState> WorldRobotsAt(const World& world, double t);
// The zone scene of one camera (for rendering and scoring); its options' bumps are the world's
// bumps of that camera (zone cleared).
ZoneScene CameraScene(const World& world, size_t camera);

void SaveWorldOptions(const std::string& path, const WorldOptions& options);
WorldOptions LoadWorldOptions(const std::string& path);

// What a sim: file holds, read from its top-level `kind` key: `kind: world` (SaveWorldOptions)
// is a world, no kind key is a zone scene (SaveSceneOptions). Throws util::ConfigError naming
// the file when it is missing or malformed YAML, is not a map, or has another kind.
enum class SimFileKind { kScene, kWorld };
SimFileKind LoadSimFileKind(const std::string& path);

}  // namespace birdseye::sim
