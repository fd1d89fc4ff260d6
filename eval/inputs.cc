#include "eval/inputs.h"

#include <algorithm>
#include <filesystem>

#include <nlohmann/json.hpp>

#include "core/record/log_reader.h"
#include "core/util/config_error.h"
#include "core/util/delimited.h"
#include "core/wire/wire.h"

namespace birdseye::eval {

namespace {
double Seconds(int64_t ns) { return ns * 1e-9; }

void SortByTime(std::vector<Pose2>* v) {
  std::stable_sort(v->begin(), v->end(), [](const Pose2& a, const Pose2& b) { return a.t < b.t; });
}
}  // namespace

Recording LoadRecording(const std::string& path) {
  const auto segments = record::Segments(path);
  if (segments.empty()) throw util::ConfigError(path, "", "no MCAP recording (.mcap file or folder of them) here");
  record::LogReadStats stats;
  const auto messages = record::ReadTopics(segments, {wire::kTopicTrack, wire::kTopicWorld, wire::kTopicBelief}, &stats);
  Recording r;
  r.incomplete_segments = stats.incomplete_segments;
  const bool has_track = std::any_of(messages.begin(), messages.end(), [](const auto& m) { return m.topic == wire::kTopicTrack; });
  r.truth_topic = has_track ? wire::kTopicTrack : wire::kTopicWorld;
  std::string why;
  std::vector<messages::Belief> beliefs;
  for (const auto& m : messages) {
    if (m.topic == r.truth_topic) {
      const auto w = wire::DecodeWorldState(m.data, &why);
      if (!w) {
        ++r.malformed;
        continue;
      }
      for (const auto& t : w->tracks) {
        if (t.state == messages::TrackState::kLost || t.state == messages::TrackState::kTentative) continue;
        r.truth[t.robot].push_back({Seconds(w->t_ns), t.x, t.y, t.yaw, true, t.vx, t.vy, t.yaw_rate});
      }
    } else if (m.topic == wire::kTopicBelief) {
      auto b = wire::DecodeBelief(m.data, &why);
      if (!b) {
        ++r.malformed;
        continue;
      }
      if (b->has_pose) r.belief[b->robot].push_back({Seconds(b->Time()), b->x, b->y, b->yaw});
      if (!b->objects.empty()) r.objects[b->robot];  // reports objects: every belief of it counts
      beliefs.push_back(std::move(*b));
    }
  }
  // The object beliefs of robots that report objects, empty ones included.
  for (auto& b : beliefs) {
    if (r.objects.count(b.robot)) r.objects[b.robot].push_back({Seconds(b.Time()), std::move(b.objects)});
  }
  for (auto& [_, v] : r.truth) SortByTime(&v);
  for (auto& [_, v] : r.belief) SortByTime(&v);
  for (auto& [_, v] : r.objects) {
    std::stable_sort(v.begin(), v.end(), [](const ObjectBelief& a, const ObjectBelief& b) { return a.t < b.t; });
  }
  if (r.truth.empty()) throw util::ConfigError(path, r.truth_topic, "the recording holds no ground-truth tracks");
  return r;
}

void AddFrames(const std::string& input, FrameLog* log) {
  std::string zone, file = input;
  const auto eq = input.find('=');
  if (eq != std::string::npos && input.size() > 6 && input.substr(input.size() - 6) == ".jsonl") {
    zone = input.substr(0, eq);
    file = input.substr(eq + 1);
  }
  namespace fs = std::filesystem;
  if (fs::path(file).extension() == ".jsonl") {
    if (zone.empty()) zone = fs::path(file).stem().string();
    util::DelimitedOptions options;
    options.split = util::Split::kNone;  // a JSON object per line
    options.comment = '\0';
    const auto lines = util::ReadDelimited(file, options, "node output (JSON lines)");
    auto& frames = log->frames[zone];
    for (const auto& row : lines.rows) {
      try {
        const auto j = nlohmann::json::parse(row.text);
        const double t = Seconds(j.at("t_capture_ns").get<int64_t>());
        const uint64_t seq = j.at("seq").get<uint64_t>();
        frames.push_back(t);
        for (const auto& d : j.at("detections")) {
          log->sightings.push_back({t, zone, seq, d.at("tag").get<int>(), d.value("robot", ""), d.at("x").get<double>(),
                                    d.at("y").get<double>(), d.at("yaw").get<double>()});
        }
      } catch (const nlohmann::json::exception& e) {
        throw util::ConfigError(file, row.Where(),
                                std::string("expected a node frame (t_capture_ns, seq, detections[tag, x, y, yaw]): ") + e.what());
      }
    }
    return;
  }
  const auto segments = record::Segments(file);
  if (segments.empty()) throw util::ConfigError(file, "", "expected an MCAP recording (file or folder) or a node's .jsonl output");
  std::string why;
  for (const auto& m : record::ReadTopics(segments, {wire::kTopicFrame})) {
    const auto f = wire::DecodeZoneFrame(m.data, &why);
    if (!f) {
      ++log->malformed;
      continue;
    }
    // Receipt time on the aggregator clock orders frames of every zone on one clock.
    const double t = Seconds(static_cast<int64_t>(m.log_time_ns));
    log->frames[f->node_id].push_back(t);
    for (const auto& d : f->detections) log->sightings.push_back({t, f->node_id, f->seq, d.tag, d.robot, d.x, d.y, d.yaw});
  }
}

}  // namespace birdseye::eval
