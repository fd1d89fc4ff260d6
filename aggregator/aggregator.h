#pragma once
// The aggregator's core, free of sockets: Feed() zone frames and node statuses as they arrive,
// Tick() at the publication rate for the fused world state. One track per robot (tracks are
// keyed by the robot's tag, so a hand-over between zones never forks a track). Clocks are
// injected: every call takes the aggregator time it happens at.
#include <cstdint>
#include <map>
#include <optional>
#include <set>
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
  double zone_forget_s = 60;       // --zone-forget: a zone neither framing nor reporting this long is dropped from world states, s
  double view_margin_m = 1.0;      // --view-margin: a zone's view is the hull of the floor/landmark tags it reported, grown by this, m
  double zone_conflict_m = 0.1;    // --zone-conflict: another zone's measurement this far from the primary zone's is refused, m (0: off)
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
  uint64_t outside_view = 0;    // detections outside their zone's view (or from a zone whose view is unknown)
  uint64_t zone_conflict = 0;   // detections of a robot its primary zone sees elsewhere (--zone-conflict)
  uint64_t zones_forgotten = 0; // zones dropped after --zone-forget without a frame or status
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
  // Views (when the layout has surveyed floor or landmark tags; with none every zone sees
  // everywhere): each zone's view is the convex hull of the tags it has reported in known_tags
  // (every frame's, united), grown by --view-margin. A detection outside its zone's view, or from
  // a zone that has reported no tag yet, neither creates nor moves a track (stats().outside_view).
  // Conflicts: while a robot's primary zone sees it (within --zone-memory), another zone's
  // detection further than --zone-conflict from the primary's latest (moved on at the track's
  // velocity) is not used (stats().zone_conflict): a second zone cannot drag a track away from
  // where its primary zone sees the robot.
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
  // zone_back, track_lost) to *events when given. Zones not heard from (no frame, no status) for
  // --zone-forget are forgotten first: gone from the world state, their views and offsets.
  messages::WorldState Tick(int64_t now_ns, std::vector<messages::Event>* events);

  // A node's capture time on the aggregator clock (its known clock offset applied).
  int64_t ToAggregatorTime(const std::string& node_id, int64_t node_ns) const;
  // One robot's track at now_ns: from the measurements up to now_ns, so a late frame's instant
  // gets the state of that instant (Tracker::StateAt). False when the robot has no track or
  // now_ns is older than the filter's reorder window keeps.
  bool TrackAt(const std::string& robot, int64_t now_ns, messages::Track* out) const;

  const AggregatorStats& stats() const { return stats_; }
  // Whether a zone is known (framed or reported, not forgotten), and how many are.
  bool HasZone(const std::string& node_id) const { return zones_.count(node_id) > 0; }
  size_t zone_count() const { return zones_.size(); }

 private:
  struct RobotTrack {
    std::string robot;  // the layout robot's name
    int tag = 0;        // and its tag
    Tracker filter;
    std::string primary_zone;
    std::map<std::string, int64_t> zone_last_seen;  // zone -> capture time of its latest measurement
    std::map<std::string, Eigen::Vector2d> zone_last_xy;  // zone -> that measurement's position, m
    int64_t last_seen_ns = 0;
    bool lost_reported = false;
  };
  struct ZoneInfo {
    int64_t last_frame_ns = 0;  // receive time
    int64_t last_heard_ns = 0;  // receive time of its latest frame or status
    std::set<int> view_tags;    // layout tags it has reported (known_tags)
    std::vector<Eigen::Vector2d> view;  // their corners' convex hull, counter-clockwise, m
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
  // The track at now_ns (Tracker::StateAt); nullopt when now_ns is older than the filter keeps.
  std::optional<messages::Track> MakeTrack(const RobotTrack& t, int64_t now_ns) const;
  // Adds a frame's known tags to its zone's view.
  void LearnView(ZoneInfo* zone, const std::vector<int>& known_tags) const;
  // Whether p is in the zone's view grown by the margin (always with views_ off).
  bool InView(const ZoneInfo& zone, const Eigen::Vector2d& p) const;
  // Drops zones not heard from for zone_forget_s, and what tracks keep of them.
  void ForgetZones(int64_t now_ns);

  field::FieldLayout layout_;
  AggregatorOptions options_;
  std::map<std::string, RobotTrack> tracks_;  // by robot name
  std::map<std::string, ZoneInfo> zones_;
  AggregatorStats stats_;
  FieldEvents field_events_;
  uint64_t seq_ = 0;
  bool views_ = false;  // the layout has surveyed tags: zones' views are learnt and enforced
};

}  // namespace birdseye::aggregator
