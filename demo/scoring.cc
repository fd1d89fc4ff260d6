#include "demo/scoring.h"

#include <cmath>
#include <set>

#include "core/geometry/polyline.h"
#include "core/util/statistics.h"
#include "eval/inputs.h"

namespace birdseye::demo {

RunScorer::RunScorer(TruthAt truth, int64_t start_ns, double seconds, int robots)
    : truth_(std::move(truth)),
      start_ns_(start_ns),
      end_ns_(start_ns + static_cast<int64_t>(seconds * 1e9)),
      seconds_(seconds),
      robots_(robots) {}

void RunScorer::OnTracks(const messages::WorldState& state) {
  if (state.t_ns < start_ns_) return;
  std::vector<sim::RobotState> truth;
  bool truth_taken = false;
  for (const auto& track : state.tracks) {
    if (track.state != messages::TrackState::kConfirmed) continue;
    if (!truth_taken) {
      truth = truth_((state.t_ns - start_ns_) * 1e-9);
      truth_taken = true;
    }
    for (const auto& r : truth) {
      if (r.name != track.robot) continue;
      errors_[track.robot].position_mm.push_back(1000 * std::hypot(track.x - r.x, track.y - r.y));
      errors_[track.robot].yaw_deg.push_back(std::abs(std::remainder(track.yaw - r.yaw, 2 * M_PI)) * 180 / M_PI);
    }
  }
}

void RunScorer::OnZoneFrame(const messages::ZoneFrame& frame) {
  if (frame.t_capture_ns < start_ns_ || frame.t_capture_ns >= end_ns_) return;
  const auto error_mm = [this](const messages::Detection& d, int64_t t_ns) -> std::optional<double> {
    for (const auto& r : truth_((t_ns - start_ns_) * 1e-9)) {
      if (r.name == d.robot) return 1000 * std::hypot(d.x - r.x, d.y - r.y);
    }
    return std::nullopt;
  };
  for (const auto& d : frame.detections) {
    if (d.robot.empty()) continue;
    const int64_t own_ns = d.t_capture_ns != 0 ? d.t_capture_ns : frame.t_capture_ns;
    const auto own = error_mm(d, own_ns), at_frame = error_mm(d, frame.t_capture_ns);
    if (!own || !at_frame) continue;
    own_errors_mm_.push_back(*own);
    frame_errors_mm_.push_back(*at_frame);
    own_instants_ += d.t_capture_ns != 0;
  }
}

void RunScorer::OnWorld(const messages::WorldState& state) {
  ++world_states_;
  std::set<std::string> names;
  for (const auto& track : state.tracks) names.insert(track.robot);
  if (names.size() != state.tracks.size() || static_cast<int>(state.tracks.size()) > robots_) ++duplicate_states_;
  OnZoneCounts(state);
  last_world_ = state;
}

void RunScorer::OnZoneCounts(const messages::WorldState& state) {
  for (const auto& z : state.zones) zones_[z.node_id].received = z.frames;
}

void RunScorer::OnStatus(const messages::NodeStatus& status) {
  ZoneFrames& z = zones_[status.node_id];
  z.processed = status.frames;
  z.dropped = status.dropped_frames;
  z.unreadable = status.bad_frames;
  z.captured = z.processed + z.dropped + z.unreadable;
  z.link_dropped = status.dropped_messages;
  z.final = status.camera_state == messages::CameraState::kEnded;
}

bool RunScorer::AllZonesFinal(int zones) const {
  int final = 0;
  for (const auto& [id, z] : zones_) final += z.final;
  return final >= zones;
}

void RunScorer::OnEvent(const messages::Event& event) {
  handovers_ += event.kind == messages::EventKind::kHandover;
  const bool in_run = event.t_ns >= start_ns_ && event.t_ns < end_ns_;
  if (in_run && event.kind == messages::EventKind::kLineCross) ++crossings_[event.subject];
  if (in_run && event.kind == messages::EventKind::kRegionEnter) ++corner_visits_[event.subject];
  // A track lost while the robots drive is a break in its continuity.
  lost_during_run_ += event.kind == messages::EventKind::kTrackLost && event.t_ns > start_ns_ && event.t_ns < end_ns_;
}

double RunScorer::MeanErrorMm() const {
  double sum = 0;
  size_t n = 0;
  for (const auto& [robot, e] : errors_) {
    for (double v : e.position_mm) sum += v;
    n += e.position_mm.size();
  }
  return n ? sum / n : 0;
}

RunScore RunScorer::Score(const std::vector<std::string>& robots, const field::Line& finish, double step_s) const {
  RunScore s;
  const auto truth_crossings = TrueCrossings(truth_, finish, seconds_, step_s);
  for (const auto& name : robots) {
    RobotScore r;
    r.robot = name;
    if (const auto it = errors_.find(name); it != errors_.end()) {
      const util::Summary position = util::Summarise(it->second.position_mm);
      r.samples = position.n;
      r.mean_mm = position.mean;
      r.p95_mm = util::Percentile(it->second.position_mm, 0.95);
      r.max_mm = position.max;
      r.mean_yaw_deg = util::Summarise(it->second.yaw_deg).mean;
    }
    if (const auto it = crossings_.find(name); it != crossings_.end()) r.finish_crossings = it->second;
    if (const auto it = truth_crossings.find(name); it != truth_crossings.end()) r.finish_crossings_truth = it->second;
    if (const auto it = corner_visits_.find(name); it != corner_visits_.end()) r.corner_visits = it->second;
    s.robots.push_back(r);
  }
  s.zones = zones_;
  s.handovers = handovers_;
  s.duplicate_states = duplicate_states_;
  s.tracks_lost_during_run = lost_during_run_;
  s.world_states = world_states_;
  s.detections.samples = own_errors_mm_.size();
  s.detections.own_instants = own_instants_;
  s.detections.own_mean_mm = util::Summarise(own_errors_mm_).mean;
  s.detections.own_p95_mm = util::Percentile(own_errors_mm_, 0.95);
  s.detections.frame_mean_mm = util::Summarise(frame_errors_mm_).mean;
  s.detections.frame_p95_mm = util::Percentile(frame_errors_mm_, 0.95);
  return s;
}

std::map<std::string, int> TrueCrossings(const TruthAt& truth, const field::Line& line, double seconds, double step_s) {
  std::map<std::string, int> crossings;
  std::map<std::string, Eigen::Vector2d> previous;
  for (int k = 0; k * step_s <= seconds; ++k) {
    for (const auto& r : truth(k * step_s)) {
      const Eigen::Vector2d p(r.x, r.y);
      auto& count = crossings[r.name];
      if (const auto it = previous.find(r.name); it != previous.end()) {
        if (geometry::SegmentsCross(it->second, p, line.a, line.b, nullptr, nullptr)) ++count;
      }
      previous[r.name] = p;
    }
  }
  return crossings;
}

bool Passed(const RunScore& score, int zones) {
  int delivering = 0;
  for (const auto& [id, z] : score.zones) delivering += z.received > 0;
  return score.duplicate_states == 0 && delivering == zones && score.world_states > 0;
}

nlohmann::json SummaryJson(const RunScore& score, const std::vector<std::string>& logs) {
  nlohmann::json summary{{"robots", nlohmann::json::object()}, {"zones", nlohmann::json::object()}};
  for (const auto& r : score.robots) {
    summary["robots"][r.robot] = {{"samples", r.samples},
                                  {"mean_mm", r.mean_mm},
                                  {"p95_mm", r.p95_mm},
                                  {"max_mm", r.max_mm},
                                  {"mean_yaw_deg", r.mean_yaw_deg},
                                  {"finish_crossings", r.finish_crossings},
                                  {"finish_crossings_truth", r.finish_crossings_truth},
                                  {"corner_visits", r.corner_visits}};
  }
  for (const auto& [zone, z] : score.zones) {
    summary["zones"][zone] = {{"frames", z.received}, {"captured", z.captured},   {"processed", z.processed},
                              {"dropped", z.dropped}, {"unreadable", z.unreadable}, {"link_dropped", z.link_dropped},
                              {"final", z.final}};
  }
  const DetectionTiming& d = score.detections;
  summary["detections"] = {{"samples", d.samples},         {"own_instants", d.own_instants}, {"own_mean_mm", d.own_mean_mm},
                           {"own_p95_mm", d.own_p95_mm},   {"frame_mean_mm", d.frame_mean_mm},
                           {"frame_p95_mm", d.frame_p95_mm}};
  summary["handovers"] = score.handovers;
  summary["duplicates"] = score.duplicate_states;
  summary["tracks_lost_during_run"] = score.tracks_lost_during_run;
  summary["world_states"] = score.world_states;
  summary["logs"] = logs;
  return summary;
}

std::optional<BeliefScore> ScoreBeliefs(const std::string& log_dir, const std::string& robot, double view_radius_m) {
  const auto rec = eval::LoadRecording(log_dir);
  if (!rec.belief.count(robot) || !rec.truth.count(robot)) return std::nullopt;
  BeliefScore s;
  s.self = eval::EvaluateSelfloc(robot, rec.truth.at(robot), rec.belief.at(robot), {});
  s.markdown = eval::SelflocMarkdown({s.self});
  if (rec.objects.count(robot)) {
    eval::ObjectOptions oo;
    oo.view_radius_m = view_radius_m;
    s.objects = eval::EvaluateObjects(robot, rec.objects.at(robot), rec.truth, oo);
    s.markdown += '\n';
    s.markdown += eval::ObjectsMarkdown({*s.objects}, oo.radius_m);
  }
  return s;
}

nlohmann::json BeliefJson(const BeliefScore& score, double injected_x_m, double injected_y_m, int phantoms_sent) {
  nlohmann::json j{{"robot", score.self.robot},
                   {"poses", score.self.matched},
                   {"ape_mean_mm", 1000 * score.self.position_m.mean},
                   {"bias_x_mm", 1000 * score.self.bias_x_m},
                   {"bias_y_mm", 1000 * score.self.bias_y_m},
                   {"injected_x_mm", 1000 * injected_x_m},
                   {"injected_y_mm", 1000 * injected_y_m},
                   {"phantoms_sent", phantoms_sent}};
  if (score.objects) {
    j["hallucinations"] = score.objects->hallucinations;
    j["oversight_rate"] = score.objects->OversightRate();
    j["matched_error_mm"] = 1000 * score.objects->match_error_m.mean;
  }
  return j;
}

}  // namespace birdseye::demo
