#pragma once
// Standard simulated scenes: one zone's camera over a floor with surveyed tags, robots driving
// closed lanes, and calibration board poses. Everything derives from ZoneSceneOptions and its
// seed, so a scene file of options reproduces the same world in any process.
#include <string>
#include <vector>

#include "core/field/field_layout.h"
#include "core/geometry/camera_model.h"
#include "core/geometry/pose.h"
#include <yaml-cpp/yaml.h>

#include "sim/renderer.h"

namespace birdseye::sim {

// A knock to a camera's mounting: from t on, its true pose is moved by (dx, dy, dz) in the
// polygon frame and turned by droll, dpitch, dyaw about the polygon's x, y and z axes through
// the camera centre (in that order: yaw * pitch * roll * the pose's rotation). Bumps add up, in
// order of t. Scene and world files hold them as `bumps:`, a list of maps
//   bumps:
//     - {t: 20, dx: 0.003, dpitch: 0.2}        # seconds from the start; m; degrees
//     - {t: 40, zone: zone2, dyaw: -0.5}       # world files: which camera (zone1..)
// with every key but t optional (0). The frames, and the true pose of a moment
// (TruePoseAt), follow; the zone files written from the truth (birdseye-sim zone) keep the
// pose at t = 0.
struct CameraBump {
  double t_s = 0;                  // seconds from the start of the run
  std::string zone;                // world files: the camera's name (zone1..); "" in scene files
  double dx = 0, dy = 0, dz = 0;   // m, polygon frame
  double droll_deg = 0, dpitch_deg = 0, dyaw_deg = 0;  // degrees
};

// polygon_from_camera with the bumps of `zone` ("" for a scene's) at or before t applied.
geometry::Isometry3 BumpedPose(const geometry::Isometry3& polygon_from_camera, const std::vector<CameraBump>& bumps,
                               double t_s, const std::string& zone = "");
// How many of the bumps of `zone` are at or before t (the renderer changes when this does).
size_t BumpsBefore(const std::vector<CameraBump>& bumps, double t_s, const std::string& zone = "");

// Upper bounds of scene and world options (flags and files alike).
inline constexpr int kMaxSimImageSide = 8192;      // width, height, px
inline constexpr double kMaxSimCameraHeight = 20;  // camera_height, m
inline constexpr double kMaxSimFps = 1000;         // fps, Hz
inline constexpr double kMaxSimSpeed = 10;         // max_speed, m/s

struct ZoneSceneOptions {
  int width = 1280;          // image size, px
  int height = 720;
  geometry::LensModel model = geometry::LensModel::kPinhole;
  double hfov_deg = 70;      // horizontal field of view, degrees (fisheye default 120 via tools)
  double camera_height = 2.2;  // camera centre above the floor, m
  double tilt_deg = 4;       // camera tilt away from nadir, degrees
  double floor_tag_size = 0.12;  // m
  double robot_tag_size = 0.10;  // m
  int robots = 3;            // robots r1..rN; heights spread over 0.08..0.20 m
  double max_speed = 1.0;    // fastest robot's speed, m/s
  double fps = 30;           // frame rate of trajectories, Hz
  uint32_t seed = 1;         // camera mounting jitter, noise
  double readout_time_s = 0;  // rolling shutter (file key readout_time): row 0's exposure start to the last row's, s, 0..1; 0: global shutter; the true camera's readout_time_s
  RenderOptions render;      // supersampling, blur, noise, exposure, JPEG... of frames
  std::vector<CameraBump> bumps;  // the camera knocked mid-run (file key `bumps`), none by default

  bool Check(std::string* why) const;
};

struct ZoneScene {
  ZoneSceneOptions options;
  geometry::CameraModel camera;                // the true camera
  geometry::Isometry3 polygon_from_camera;     // the true mounting
  field::FieldLayout layout;                   // floor tags and robots
};

ZoneScene MakeZoneScene(const ZoneSceneOptions& options);

// The true camera pose t seconds from the start: the mounting with options.bumps applied.
geometry::Isometry3 TruePoseAt(const ZoneScene& scene, double t_s);

// The simulator's robots r1..rN: tags 100.., tag edge tag_size, tag heights spread evenly over
// 0.08..0.20 m (0.12 m for one robot), footprint radius 0.09 m.
std::vector<field::Robot> StandardRobots(int n, double tag_size);

// Poses of every robot at time t (seconds from the start).
std::vector<RobotState> RobotsAt(const ZoneScene& scene, double t);

// True when every corner of the robot's tag projects inside the image with a 2 px margin.
bool TagInView(const ZoneScene& scene, const RobotState& state);

// n board poses (camera_from_board) whose board is wholly in view with a margin, spread over the
// image and tilted up to 40 degrees, reproducible from seed.
std::vector<geometry::Isometry3> BoardPoses(const geometry::CameraModel& camera, const BoardSpec& board,
                                            int n, uint32_t seed);

// The render keys of scene and world files: supersample, blur_sigma_px, noise_sigma and the
// real-camera ones (exposure, exposure_samples, jpeg_quality, gain, read_noise, full_well,
// defocus_px, vignetting, tag_scale, tag_height_error, tag_tilt_deg, survey_sigma; see
// RenderOptions). Read: a missing key keeps the default's value; ranges as RenderOptions::Check.
void EmitRenderOptions(YAML::Emitter* out, const RenderOptions& render);
RenderOptions ReadRenderOptions(const YAML::Node& node, const std::string& path, RenderOptions defaults);
// The `bumps` key of scene and world files (nothing is written when there are none). Read: a
// missing key is no bump; throws util::ConfigError naming the file and `bumps[i].key` for a
// non-list, a non-map entry, an unknown key, a missing or negative t, or a non-finite value.
// `world`: entries may (and must) name their zone.
void EmitBumps(YAML::Emitter* out, const std::vector<CameraBump>& bumps, bool world);
std::vector<CameraBump> ReadBumps(const YAML::Node& node, const std::string& path, bool world);
// The keys scene and world files share, read with the same ranges into o's fields of the same
// names: floor_tag_size, robot_tag_size, robots, max_speed, fps, seed, readout_time
// (readout_time_s) and the render keys (a
// missing key keeps o's value). O is ZoneSceneOptions or WorldOptions. Throws util::ConfigError
// naming the file and the key.
template <class O>
void ReadSharedSimKeys(const YAML::Node& node, const std::string& path, O* o);

// Scene option files (YAML) written by `birdseye-sim zone` and read by the node's sim: source.
// Load throws util::ConfigError naming the file and key with its range (unknown keys with the
// nearest known name; every number finite and within Check's ranges).
void SaveSceneOptions(const std::string& path, const ZoneSceneOptions& options);
ZoneSceneOptions LoadSceneOptions(const std::string& path);

}  // namespace birdseye::sim
