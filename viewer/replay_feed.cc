#include "viewer/replay_feed.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "core/record/log_reader.h"
#include "core/util/config_error.h"
#include "core/wire/wire.h"

namespace birdseye::viewer {

Recording LoadRecording(const std::string& path) {
  const auto segments = record::Segments(path);
  if (segments.empty()) throw util::ConfigError(path, "", "--replay: no MCAP file there (expected a .mcap file or a folder of them)");
  Recording r;
  std::string err;
  for (const auto& m : record::ReadTopics(segments, {wire::kTopicWorld, wire::kTopicEvent, wire::kTopicBelief})) {
    if (m.topic == wire::kTopicWorld) {
      if (auto w = wire::DecodeWorldState(m.data, &err)) r.states.push_back(*w);
    } else if (m.topic == wire::kTopicEvent) {
      if (auto e = wire::DecodeEvent(m.data, &err)) r.events.push_back(*e);
    } else if (auto b = wire::DecodeBelief(m.data, &err)) {
      r.beliefs.push_back(*b);
    }
  }
  std::stable_sort(r.states.begin(), r.states.end(), [](const auto& a, const auto& b) { return a.t_ns < b.t_ns; });
  std::stable_sort(r.beliefs.begin(), r.beliefs.end(), [](const auto& a, const auto& b) { return a.Time() < b.Time(); });
  if (r.states.empty()) throw util::ConfigError(path, "", std::string("--replay: no ") + wire::kTopicWorld + " messages in the recording");
  return r;
}

void SeekTo(const Recording& rec, int64_t t_ns, double trail_s, Model* model) {
  model->Reset();
  const int64_t from = t_ns - static_cast<int64_t>(trail_s * 1e9);
  auto it = std::lower_bound(rec.states.begin(), rec.states.end(), from, [](const auto& s, int64_t t) { return s.t_ns < t; });
  for (; it != rec.states.end() && it->t_ns <= t_ns; ++it) model->Feed(*it);
  for (const auto& e : rec.events) {
    if (e.t_ns <= t_ns && e.t_ns > from) model->AddEvent(e);
  }
  for (const auto& b : rec.beliefs) {
    if (b.Time() > t_ns) break;
    if (b.Time() > from) model->AddBelief(b);
  }
}

bool ReplayOptions::Check(double length_s, std::string* why) const {
  auto fail = [why](const std::string& reason) { return util::Reject(why, reason); };
  std::ostringstream s;
  if (!(std::isfinite(start_s) && start_s >= 0 && start_s <= length_s)) {
    s << "--time: expected 0.." << length_s << " s (the recording's length), got " << start_s;
    return fail(s.str());
  }
  if (!(std::isfinite(speed) && speed > 0)) {
    s << "--speed: expected more than 0, got " << speed;
    return fail(s.str());
  }
  if (!(std::isfinite(trail_s) && trail_s >= 0)) {
    s << "--trail: expected 0 s or more, got " << trail_s;
    return fail(s.str());
  }
  return true;
}

ReplayFeed::ReplayFeed(Recording recording, std::string source, const ReplayOptions& o)
    : recording_(std::move(recording)),
      source_(std::move(source)),
      trail_s_(o.trail_s),
      hold_(o.hold),
      position_s_(o.start_s),
      speed_(o.speed),
      playing_(o.playing) {
  std::string why;
  if (!o.Check(recording_.length_s(), &why)) throw util::ConfigError(source_, "", why);
}

void ReplayFeed::Advance(double dt_s, Model* model) {
  if (playing_ && !hold_) {
    position_s_ = std::min(position_s_ + dt_s * speed_, length_s());
    stale_ = true;
  }
  if (!stale_ || recording_.states.empty()) return;
  SeekTo(recording_, recording_.states.front().t_ns + static_cast<int64_t>(position_s_ * 1e9), trail_s_, model);
  stale_ = false;
}

void ReplayFeed::Step() {
  playing_ = false;
  Seek(position_s_ + 1.0 / 30);
}

void ReplayFeed::Seek(double position_s) {
  position_s_ = std::clamp(position_s, 0.0, length_s());
  stale_ = true;
}

}  // namespace birdseye::viewer
