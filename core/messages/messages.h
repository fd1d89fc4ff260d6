#pragma once
// The domain types that cross process boundaries: what a node reports per frame (tier 1), its
// health, and the fused world the aggregator publishes (tier 2). Plain structs; no protobuf here
// (core/wire converts). Units: metres, radians, nanoseconds; polygon frame.
#include <array>
#include <cstdint>
#include <iosfwd>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

namespace birdseye::messages {

// One decoded robot tag on one camera frame (see proto Detection).
struct Detection {
  int tag = 0;
  std::string robot;
  // Raw pixels, OpenCV convention; zero when the sender gave none (Eigen leaves its own
  // default uninitialised).
  std::array<Eigen::Vector2d, 4> corners_px = {Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero(),
                                               Eigen::Vector2d::Zero()};
  float decision_margin = 0;
  int hamming = 0;
  double x = 0, y = 0, yaw = 0;               // m, m, rad
  Eigen::Matrix2d cov_xy = Eigen::Matrix2d::Zero();  // m^2
  double yaw_var = 0;                          // rad^2
  double tag_height = 0;                       // m
  // This detection's own capture instant, node clock (ns): the frame's t_capture_ns + the tag
  // centre's row / (rows - 1) x readout time + exposure / 2; 0: the frame's (see proto).
  int64_t t_capture_ns = 0;

  // Field by field; exact (no tolerance), as a codec round trip must be.
  bool operator==(const Detection&) const = default;
};

// Tier 1: everything one node saw on one frame (see proto ZoneFrame).
struct ZoneFrame {
  std::string node_id;
  uint64_t seq = 0;
  int64_t t_capture_ns = 0;  // node clock: the start of row 0's exposure
  int64_t t_sent_ns = 0;     // node clock
  uint32_t image_width = 0, image_height = 0;
  std::vector<Detection> detections;
  std::vector<int> known_tags;
  double detect_ms = 0, map_ms = 0;
  // Field by field, exact.
  bool operator==(const ZoneFrame&) const = default;
};

// What a node's camera is doing; the values follow proto CameraState.
enum class CameraState { kUnknown, kOk, kNoFrames, kEnded, kReopening };

// A node's health (see proto NodeStatus).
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
  uint64_t source_reopens = 0;   // live source reopened after failing or going silent
  std::string source_error;      // why the live source failed, while reopening; "" otherwise
  std::string version;           // the node's build, util::VersionLine("birdseye-node")
  std::string config_source;     // "files", "site", "cache"; "" camera-only (no zone yet)
  std::string config_error;      // why the newest site file was refused, naming file and field; "" none
  std::string site_revision;     // digest of the site files in use; "" with --zone/--field
  double drift_mm = 0;           // live camera centre minus the zone file's, mm
  double drift_floor_mm = 0;     // RMS floor-point shift between the file's and the live pose, mm
  double drift_px = 0;           // RMS floor-tag reprojection through the file's pose, px
  uint32_t drift_tags = 0;       // floor tags in the drift window; 0: drift not measured
  uint64_t reregistrations = 0;  // times the node adopted a live pose (--auto-reregister)
  double uptime_s = 0;           // since the node started, s
  std::string serve_endpoint;    // --serve with the host name filled in; "" none
  uint64_t bad_frames = 0;       // unreadable frames skipped since start
  double floor_sigma_mm = 0;        // registration uncertainty on the floor, 1 sigma, zone centre, mm; 0 unknown
  double floor_sigma_worst_mm = 0;  // the same at the zone's worst corner, mm; 0 unknown
  // Field by field, exact; a NaN field (unknown) never compares equal.
  bool operator==(const NodeStatus&) const = default;
};

// The wire name of a camera state: "unknown", "ok", "no_frames", "ended", "reopening".
std::string ToString(CameraState s);

// A track's life cycle (see proto TrackState).
enum class TrackState { kTentative, kConfirmed, kCoasting, kLost };
// "tentative", "confirmed", "coasting", "lost".
std::string ToString(TrackState s);
// Writes ToString(s) (so test failures name states).
std::ostream& operator<<(std::ostream& os, TrackState s);

// What an Event reports. On the wire and in CSV exports each kind is its ToString name, so
// recordings made before the enum stay readable.
enum class EventKind {
  kZoneStale,    // "zone_stale": no frame from a zone for the stale time
  kZoneBack,     // "zone_back": a stale zone delivers again
  kTrackNew,     // "track_new": a robot first seen
  kTrackLost,    // "track_lost": a robot not seen for the lost time
  kHandover,     // "handover": a robot's primary zone changed
  kDropped,      // "dropped": messages dropped
  kRegionEnter,  // "region_enter"
  kRegionLeave,  // "region_leave"
  kLineCross,    // "line_cross"
  kContact,      // "contact": two footprints touch
  kContactEnd,   // "contact_end"
  kCameraMoved,         // "camera_moved": a zone's floor drift passed the threshold (value: mm)
  kCameraSettled,       // "camera_settled": its drift is back under the threshold, or it re-registered
  kCameraReregistered,  // "camera_reregistered": the node adopted a new live pose (value: floor drift, mm)
  kConfigRefused,       // "config_refused": a site file did not load (detail names file and field)
  kConfigApplied,       // "config_applied": a node runs a new site revision (detail: the revision)
  // A kind this build does not know, read from a newer birdseye's messages or recordings; its
  // wire name is kept in Event::kind_name, so the event is shown and written back, never lost.
  // Not in kAllEventKinds; the aggregator never emits it.
  kOther,
};
// Every kind, in declaration order (for tests, help texts and --kind validation).
inline constexpr std::array<EventKind, 16> kAllEventKinds = {
    EventKind::kZoneStale,     EventKind::kZoneBack,       EventKind::kTrackNew,
    EventKind::kTrackLost,     EventKind::kHandover,       EventKind::kDropped,
    EventKind::kRegionEnter,   EventKind::kRegionLeave,    EventKind::kLineCross,
    EventKind::kContact,       EventKind::kContactEnd,     EventKind::kCameraMoved,
    EventKind::kCameraSettled, EventKind::kCameraReregistered, EventKind::kConfigRefused,
    EventKind::kConfigApplied};
// The wire name: "zone_stale", ..., "config_applied" ("other" for kOther).
std::string ToString(EventKind k);
// The kind of a wire name of kAllEventKinds; nullopt for any other string (exact,
// case-sensitive; "other" included).
std::optional<EventKind> EventKindFromString(std::string_view name);
// Writes ToString(k) (so test failures name kinds).
std::ostream& operator<<(std::ostream& os, EventKind k);

// One fused robot track (see proto Track).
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
  // Field by field, exact.
  bool operator==(const Track&) const = default;
};

// The aggregator's view of one zone (see proto ZoneHealth).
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
  bool degraded = false;                // camera_moved raised and not cleared
  double drift_mm = 0, drift_floor_mm = 0, drift_px = 0;  // the node's latest drift figures (NodeStatus)
  std::string config_error;             // the node's latest config_error
  // Field by field, exact.
  bool operator==(const ZoneHealth&) const = default;
};

// Tier 2: the fused world at one tick (see proto WorldState).
struct WorldState {
  int64_t t_ns = 0;
  uint64_t seq = 0;
  std::vector<Track> tracks;  // sorted by robot name
  std::vector<ZoneHealth> zones;
  std::string aggregator_version;  // the aggregator's build, util::VersionLine("birdseye-aggregator")
  // Field by field, exact.
  bool operator==(const WorldState&) const = default;
};

// Something that happened (see proto Event).
struct Event {
  int64_t t_ns = 0;
  EventKind kind = EventKind::kZoneStale;
  // The strings have default initializers so that `{t, kind, subject, detail}` may leave the
  // rest out without a missing-initializer warning.
  std::string subject = {};  // robot or node
  std::string detail = {};
  std::string other = {};    // region, line or the other robot; "" if none
  double value = 0;          // region_leave: time spent inside, s; contact: centre distance, m
  std::string kind_name = {};  // with EventKind::kOther: the kind's wire name as received; else ""
  // Field by field, exact.
  bool operator==(const Event&) const = default;
};

// The kind's wire name: kind_name for kOther, else ToString(kind).
std::string KindName(const Event& e);

// An object a robot believes it sees (polygon frame).
struct ObservedObject {
  std::string label;  // another robot's name, "ball", ...
  double x = 0, y = 0;
  // Field by field, exact.
  bool operator==(const ObservedObject&) const = default;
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
  // Field by field, exact.
  bool operator==(const Belief&) const = default;
};

}  // namespace birdseye::messages
