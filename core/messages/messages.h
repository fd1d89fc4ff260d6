#pragma once
// The domain types that cross process boundaries: what a node reports per frame (tier 1), its
// health, and the fused world the aggregator publishes (tier 2). Plain structs; no protobuf here
// (core/wire converts). Units: metres, radians, nanoseconds; polygon frame.
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace birdseye::messages {

struct Detection {
  int tag = 0;
  std::string robot;
  std::array<Eigen::Vector2d, 4> corners_px;  // raw pixels, OpenCV convention
  float decision_margin = 0;
  int hamming = 0;
  double x = 0, y = 0, yaw = 0;               // m, m, rad
  Eigen::Matrix2d cov_xy = Eigen::Matrix2d::Zero();  // m^2
  double yaw_var = 0;                          // rad^2
  double tag_height = 0;                       // m
};

struct ZoneFrame {
  std::string node_id;
  uint64_t seq = 0;
  int64_t t_capture_ns = 0;  // node clock
  int64_t t_sent_ns = 0;     // node clock
  uint32_t image_width = 0, image_height = 0;
  std::vector<Detection> detections;
  std::vector<int> known_tags;
  double detect_ms = 0, map_ms = 0;
};

enum class CameraState { kUnknown, kOk, kNoFrames, kEnded };

struct NodeStatus {
  std::string node_id;
  int64_t t_sent_ns = 0;
  double fps = 0;
  double capture_to_result_ms = 0, detect_ms = 0, map_ms = 0;
  uint64_t frames = 0, dropped_frames = 0, dropped_messages = 0;
  double cpu_temperature_c = 0;  // NaN when unknown
  double load_1m = 0;            // NaN when unknown
  CameraState camera_state = CameraState::kUnknown;
  std::string calibration_id;
  double calibration_residual_px = 0;
  int64_t clock_offset_ns = 0;   // aggregator minus node
  double clock_rtt_ms = 0;
};

enum class TrackState { kTentative, kConfirmed, kCoasting, kLost };
std::string ToString(TrackState s);

struct Track {
  std::string robot;
  int tag = 0;
  double x = 0, y = 0, yaw = 0;
  double vx = 0, vy = 0, yaw_rate = 0;
  Eigen::Matrix2d cov_xy = Eigen::Matrix2d::Zero();
  double yaw_var = 0;
  TrackState state = TrackState::kTentative;
  int64_t last_seen_ns = 0;
  std::vector<std::string> zones;
};

struct ZoneHealth {
  std::string node_id;
  bool stale = false;
  double fps = 0;
  int64_t last_frame_ns = 0;
  int64_t clock_offset_ns = 0;
  std::string calibration_id;
  uint64_t frames = 0;  // frames received since the aggregator started
  double capture_to_aggregator_ms = 0;  // mean capture -> receipt, ms
  double transport_ms = 0;              // mean send -> receipt, ms
};

struct WorldState {
  int64_t t_ns = 0;
  uint64_t seq = 0;
  std::vector<Track> tracks;  // sorted by robot name
  std::vector<ZoneHealth> zones;
};

struct Event {
  int64_t t_ns = 0;
  std::string kind;     // zone_stale, zone_back, track_new, track_lost, handover, dropped,
                        // region_enter, region_leave, line_cross, contact, contact_end
  std::string subject;  // robot or node
  std::string detail;
  std::string other;    // region, line or the other robot; "" if none
  double value = 0;     // region_leave: time spent inside, s; contact: centre distance, m
};

// An object a robot believes it sees (polygon frame).
struct ObservedObject {
  std::string label;  // another robot's name, "ball", ...
  double x = 0, y = 0;
};

// A robot's own estimate (see proto Belief).
struct Belief {
  std::string robot;
  int64_t t_ns = 0;           // estimate time, aggregator clock; 0 = receipt time
  int64_t t_received_ns = 0;  // aggregator clock
  bool has_pose = false;
  double x = 0, y = 0, yaw = 0;
  std::vector<ObservedObject> objects;
  // The time the estimate stands for: t_ns, or receipt when the robot gave none.
  int64_t Time() const { return t_ns != 0 ? t_ns : t_received_ns; }
};

}  // namespace birdseye::messages
