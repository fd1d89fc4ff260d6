#pragma once
// The aggregator's core, free of sockets: Feed() zone frames and node statuses as they arrive,
// Tick() at the publication rate for the fused world state. One track per robot (tracks are
// keyed by the robot's tag, so a hand-over between zones never forks a track). Clocks are
// injected: every call takes the aggregator time it happens at.
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "aggregator/field_events.h"
#include "aggregator/tracker.h"
#include "core/field/field_layout.h"
#include "core/messages/messages.h"

namespace birdseye::aggregator {

struct AggregatorOptions {
  TrackerOptions tracker;
  double stale_after_s = 2.0;    // a zone without frames this long is stale, s
  double coast_after_s = 0.3;    // a track without measurements this long is coasting, s
  double lost_after_s = 2.0;     // ... and lost, s
  int confirm_updates = 3;       // measurements before a track is confirmed
  double zone_memory_s = 0.2;    // a zone still "sees" a robot this long after its last measurement, s
  FieldEventOptions field_events;  // regions, lines, footprint contact
  double moved_threshold_mm = 3;   // a zone whose floor drift (NodeStatus.drift_floor_mm) passes this on 2 statuses in a row is moved, mm
  double degraded_weight = 25;     // a moved zone's measurement variances are multiplied by this until it settles (25: sigma x 5)
  // True when every field (and tracker's, field_events') is in range; otherwise false with *why
  // naming the option as the command line spells it (--stale-after, ...) and its range.
  bool Check(std::string* why = nullptr) const;
};

struct AggregatorStats {
  uint64_t frames = 0;          // zone frames fed
  uint64_t detections = 0;      // detections fed
  uint64_t applied = 0;         // measurements used (incl. down-weighted)
  uint64_t down_weighted = 0;   // past the gate, used with less weight
  uint64_t rejected = 0;        // outliers not used
  uint64_t too_late = 0;        // older than the reorder window
  uint64_t unknown_robot = 0;   // tag not a robot of the layout
  uint64_t handovers = 0;       // a robot's primary zone changed
  uint64_t field_events = 0;    // region, line and contact events
};

// Value semantics: it owns copies of the layout and options and refers to robots by name and
// tag, never by pointer into itself, so a copy (or a moved-to object) is independent of its
// source. Not thread-safe.
class Aggregator {
 public:
  // Aborts when options fail Check (entry points check them first).
  Aggregator(const field::FieldLayout& layout, const AggregatorOptions& options);

  // Capture times are moved to the aggregator clock with the node's known offset.
  void SetClockOffset(const std::string& node_id, int64_t offset_ns);
  // Returns events (track_new, handover, and the field events of aggregator/field_events.h:
  // region_enter/leave, line_cross, contact/contact_end) caused by the frame.
  std::vector<messages::Event> Feed(const messages::ZoneFrame& frame, int64_t receive_ns);
  // A node's status: its calibration id, drift figures and config error for ZoneHealth; returns
  // the events it raises, at its receive time: config_refused (subject the node, detail its new
  // config_error), config_applied (detail the new site_revision), and the camera-moved check's. A
  // zone whose floor drift (drift_tags > 0) exceeds --moved-threshold on 2 consecutive statuses
  // raises camera_moved (subject the node, value drift_floor_mm, the figures in detail) and is
  // degraded: its measurements count with --degraded-weight times their variance. It settles
  // (camera_settled) when the drift is under half the threshold on 2 consecutive statuses, or
  // when its reregistrations count grows (camera_reregistered, value the floor drift last
  // reported, then camera_settled if it was degraded). A status without a drift figure breaks
  // either run.
  std::vector<messages::Event> FeedStatus(const messages::NodeStatus& status, int64_t receive_ns);
  // The world at now_ns: tracks predicted to now, zone health. Appends events (zone_stale,
  // zone_back, track_lost) to *events when given.
  messages::WorldState Tick(int64_t now_ns, std::vector<messages::Event>* events);

  // A node's capture time on the aggregator clock (its known clock offset applied).
  int64_t ToAggregatorTime(const std::string& node_id, int64_t node_ns) const;
  // One robot's track predicted to now_ns, as in Tick (false when the robot has no track).
  bool TrackAt(const std::string& robot, int64_t now_ns, messages::Track* out) const;

  const AggregatorStats& stats() const { return stats_; }

 private:
  struct RobotTrack {
    std::string robot;  // the layout robot's name
    int tag = 0;        // and its tag
    Tracker filter;
    std::string primary_zone;
    std::map<std::string, int64_t> zone_last_seen;  // zone -> capture time of its latest measurement
    int64_t last_seen_ns = 0;
    bool lost_reported = false;
  };
  struct ZoneInfo {
    int64_t last_frame_ns = 0;  // receive time
    int64_t clock_offset_ns = 0;
    bool stale = false;
    std::string calibration_id;
    std::string config_error, site_revision;  // the node's latest (NodeStatus)
    double fps = 0;
    uint64_t frames = 0;
    int64_t fps_window_start = 0;
    uint64_t fps_window_frames = 0;
    double capture_to_aggregator_ms = 0, transport_ms = 0;  // exponential means over ~30 frames
    // From the node's statuses: the latest drift figures and config error, the camera-moved state.
    bool status_seen = false;
    double drift_mm = 0, drift_floor_mm = 0, drift_px = 0;
    uint64_t reregistrations = 0;
    bool degraded = false;
    int over_threshold = 0, under_half = 0;  // consecutive statuses past the threshold / under half of it
  };
  // The camera-moved check of one status (FeedStatus).
  void CheckMoved(ZoneInfo* zone, const messages::NodeStatus& status, int64_t receive_ns, std::vector<messages::Event>* events);
  messages::Track MakeTrack(const RobotTrack& t, int64_t now_ns) const;

  field::FieldLayout layout_;
  AggregatorOptions options_;
  std::map<std::string, RobotTrack> tracks_;  // by robot name
  std::map<std::string, ZoneInfo> zones_;
  AggregatorStats stats_;
  FieldEvents field_events_;
  uint64_t seq_ = 0;
};

}  // namespace birdseye::aggregator
