#pragma once
// Scoring a demo run against the simulator's truth: what the aggregator published while the
// robots drove (tracks, world states, events) gives per-robot position and yaw errors, duplicate
// tracks, hand-overs, finish-line crossings (against the true paths' crossings), corner visits
// and tracks lost; the recorded beliefs of the simulated student's robot are evaluated against
// the recorded truth. summary.json is made here. A pure stage: the caller feeds decoded messages
// and the truth comes in as a function, so tests drive it with synthetic tracks.
#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/field/field_layout.h"
#include "core/messages/messages.h"
#include "eval/objects.h"
#include "eval/selfloc.h"
#include "sim/renderer.h"

namespace birdseye::demo {

// The true robots (polygon frame, m, rad) tau_s seconds after the robots start driving; tau_s
// may be negative or past the run. sim::WorldRobotsAt for the demo's world.
using TruthAt = std::function<std::vector<sim::RobotState>(double tau_s)>;

// One robot's figures over a run.
struct RobotScore {
  std::string robot;
  size_t samples = 0;              // confirmed track updates scored against the truth
  double mean_mm = 0;              // position error, mm
  double p95_mm = 0;               // util::Percentile(errors, 0.95), mm
  double max_mm = 0;               // mm
  double mean_yaw_deg = 0;         // |wrapped yaw error|, degrees
  uint64_t finish_crossings = 0;   // line_cross events while the robots drove
  int finish_crossings_truth = 0;  // crossings of the finish line by the true path
  uint64_t corner_visits = 0;      // region_enter events while the robots drove
};

// One zone's frames over a run, from its camera to the aggregator: the node's latest NodeStatus
// (its counts since it started) and the aggregator's latest ZoneHealth.
struct ZoneFrames {
  uint64_t captured = 0;      // frames the camera gave: processed + dropped + unreadable
  uint64_t processed = 0;     // frames the node's pipeline ran on (NodeStatus.frames)
  uint64_t dropped = 0;       // frames the camera gave while the node was still busy, skipped by the latest-frame policy (NodeStatus.dropped_frames)
  uint64_t unreadable = 0;    // frames that did not decode (NodeStatus.bad_frames)
  uint64_t link_dropped = 0;  // messages the node's link dropped, its queue full or no aggregator (NodeStatus.dropped_messages)
  uint64_t received = 0;      // zone frames the aggregator received from the node (ZoneHealth.frames)
  bool final = false;         // the node's last status came after its camera ended: the counts are its totals
};

// The nodes' own robot detections (ZoneFrames, before fusion) scored against the truth twice: at
// each detection's own capture instant (Detection::t_capture_ns when non-zero, else its frame's
// time) and at its frame's time (the start of row 0's exposure). On a rolling-shutter camera
// with an exposure, the first is the honest one; the two are equal when no detection carries its
// own instant.
struct DetectionTiming {
  size_t samples = 0;           // robot detections scored
  size_t own_instants = 0;      // of them, those that carried their own t_capture_ns
  double own_mean_mm = 0;       // position error at each detection's own instant, mm
  double own_p95_mm = 0;        // mm
  double frame_mean_mm = 0;     // position error at the frame's time, mm
  double frame_p95_mm = 0;      // mm
};

// The figures of a run, as summary.json holds them (without the logs and the beliefs).
struct RunScore {
  std::vector<RobotScore> robots;               // in the order asked for
  std::map<std::string, ZoneFrames> zones;      // by node id
  uint64_t handovers = 0;                       // handover events
  uint64_t duplicate_states = 0;                // world states with a robot twice or more tracks than robots
  uint64_t tracks_lost_during_run = 0;          // track_lost events while the robots drove
  uint64_t world_states = 0;                    // world states received
  DetectionTiming detections;                   // the nodes' detections (OnZoneFrame)
};

// Accumulates what the aggregator publishes during one run. The run's robots drive from
// start_ns (wall clock, ns) for `seconds`; `robots` is how many there are. Not thread-safe.
class RunScorer {
 public:
  RunScorer(TruthAt truth, int64_t start_ns, double seconds, int robots);

  // A track update (wire::kTopicTrack): every confirmed track at or after the start is scored
  // against the truth at the state's time, matched by robot name.
  void OnTracks(const messages::WorldState& state);
  // A world state (wire::kTopicWorld): counted, checked for duplicate tracks, zone frame counts
  // taken; the latest is kept for the status line.
  void OnWorld(const messages::WorldState& state);
  // A world state after the run (while the nodes finish): only the zones' received counts taken.
  void OnZoneCounts(const messages::WorldState& state);
  // A node's status (wire::kTopicStatus): its frame counts taken.
  void OnStatus(const messages::NodeStatus& status);
  // True when `zones` nodes have sent their final status (after their camera ended).
  bool AllZonesFinal(int zones) const;
  // An event (wire::kTopicEvent): hand-overs at any time; crossings, corner visits and lost
  // tracks only while the robots drive.
  void OnEvent(const messages::Event& event);

  // A node's zone frame (wire::kTopicFrame, e.g. read back from the recording; node clock = the
  // wall clock of start_ns, as on one machine): each robot detection during the run is scored
  // against the truth at its own instant and at the frame's time (DetectionTiming).
  void OnZoneFrame(const messages::ZoneFrame& frame);

  // Mean position error over every sample so far, mm (0 before any).
  double MeanErrorMm() const;
  uint64_t handovers() const { return handovers_; }
  // The latest world state (empty before any).
  const messages::WorldState& last_world() const { return last_world_; }

  // The figures for the named robots, in that order; the truth's crossings of `finish` are
  // counted on the true paths sampled every step_s seconds over the run.
  RunScore Score(const std::vector<std::string>& robots, const field::Line& finish, double step_s = 0.005) const;

 private:
  struct Errors {
    std::vector<double> position_mm, yaw_deg;
  };
  TruthAt truth_;
  int64_t start_ns_, end_ns_;
  double seconds_;
  int robots_;
  std::map<std::string, Errors> errors_;
  std::vector<double> own_errors_mm_, frame_errors_mm_;  // OnZoneFrame's, one per detection
  size_t own_instants_ = 0;
  std::map<std::string, uint64_t> crossings_, corner_visits_;
  std::map<std::string, ZoneFrames> zones_;
  uint64_t handovers_ = 0, duplicate_states_ = 0, lost_during_run_ = 0, world_states_ = 0;
  messages::WorldState last_world_;
};

// Crossings of `line` by each robot's true path, sampled every step_s seconds from 0 to
// `seconds` (inclusive), by robot name.
std::map<std::string, int> TrueCrossings(const TruthAt& truth, const field::Line& line, double seconds, double step_s);

// The demo's own checks: no duplicate tracks, every one of `zones` zones delivered frames to the
// aggregator, and world states arrived.
bool Passed(const RunScore& score, int zones);

// summary.json without "belief": robots (samples, mean_mm, p95_mm, max_mm, mean_yaw_deg,
// finish_crossings, finish_crossings_truth, corner_visits), detections (samples, own_instants,
// own_mean_mm, own_p95_mm, frame_mean_mm, frame_p95_mm), zones (frames: received by the
// aggregator; captured, processed, dropped, unreadable, link_dropped, final), handovers,
// duplicates, tracks_lost_during_run, world_states and logs (the MCAP files).
nlohmann::json SummaryJson(const RunScore& score, const std::vector<std::string>& logs);

// A robot's recorded beliefs evaluated against the recorded truth, as a class would afterwards.
struct BeliefScore {
  eval::SelflocResult self;
  std::optional<eval::ObjectResult> objects;  // when the robot reported objects
  std::string markdown;                       // the selfloc table, then the objects table
};

// The beliefs of `robot` in the recording folder log_dir, objects seen within view_radius_m
// (m); nullopt when the recording holds no beliefs or no truth for it. Throws what
// eval::LoadRecording throws for an unreadable recording.
std::optional<BeliefScore> ScoreBeliefs(const std::string& log_dir, const std::string& robot, double view_radius_m);

// summary.json's "belief": the evaluation beside what was injected (offsets in m, phantoms sent).
nlohmann::json BeliefJson(const BeliefScore& score, double injected_x_m, double injected_y_m, int phantoms_sent);

}  // namespace birdseye::demo
