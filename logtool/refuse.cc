#include "logtool/refuse.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <tuple>

#include <CLI/CLI.hpp>

#include "aggregator/aggregator_flags.h"
#include "core/geometry/pose.h"
#include "core/record/log_reader.h"
#include "core/util/logging.h"
#include "core/record/recorder.h"
#include "core/record/recording_flags.h"
#include "core/util/config_error.h"
#include "core/util/journal.h"
#include "core/wire/wire.h"

namespace birdseye::logtool {

namespace fs = std::filesystem;

bool RefuseOptions::Check(std::string* why) const {
  auto fail = [why](const std::string& reason) { return util::Reject(why, reason); };
  if (recording.empty()) return fail("RECORDING is required (an MCAP segment or a folder of them)");
  if (field_path.empty()) return fail("--field is required (the field layout the recording was made with)");
  if (out.empty()) return fail("--out is required (a folder for the re-fused segments)");
  if (!(rate_hz >= 0 && rate_hz <= 1000)) return fail("--rate must be within [0, 1000] Hz (0: the recorded world instants)");
  if (!(segment_seconds > 0)) return fail("--segment-seconds must be > 0 s");
  return router.Check(why) && core.Check(why);
}

namespace {

// A birdseye/track pose: robot, capture instant, and the how-many-th at that instant (two
// zones' frames of one instant each publish the robot's track).
using PoseKey = std::tuple<std::string, int64_t, int>;

struct Pose {
  double x, y, yaw;
};

// Adds the tracks of one birdseye/track message to poses.
void AddTrackPoses(const std::string& bytes, std::map<PoseKey, Pose>* poses) {
  std::string why;
  const auto w = wire::DecodeWorldState(bytes, &why);
  if (!w) return;
  for (const auto& t : w->tracks) {
    int k = 0;
    while (poses->count({t.robot, w->t_ns, k})) ++k;
    (*poses)[{t.robot, w->t_ns, k}] = {t.x, t.y, t.yaw};
  }
}

std::vector<PoseDifference> Compare(const std::map<PoseKey, Pose>& recorded, const std::map<PoseKey, Pose>& refused) {
  std::map<std::string, PoseDifference> by_robot;
  for (const auto& [key, p] : recorded) ++by_robot[std::get<0>(key)].recorded;
  for (const auto& [key, p] : refused) ++by_robot[std::get<0>(key)].refused;
  for (const auto& [key, a] : recorded) {
    const auto it = refused.find(key);
    if (it == refused.end()) continue;
    auto& d = by_robot[std::get<0>(key)];
    const double dp = std::hypot(it->second.x - a.x, it->second.y - a.y);
    const double dyaw = std::abs(geometry::WrapAngle(it->second.yaw - a.yaw));
    ++d.matched;
    d.mean_m += dp;
    d.max_m = std::max(d.max_m, dp);
    d.mean_yaw_rad += dyaw;
    d.max_yaw_rad = std::max(d.max_yaw_rad, dyaw);
  }
  std::vector<PoseDifference> out;
  for (auto& [robot, d] : by_robot) {
    d.robot = robot;
    if (d.matched) {
      d.mean_m /= d.matched;
      d.mean_yaw_rad /= d.matched;
    }
    out.push_back(d);
  }
  return out;
}

}  // namespace

bool Refuse(const RefuseOptions& o, RefuseReport* report, std::string* why) {
  if (!o.Check(why)) return false;
  const auto segments = record::Segments(o.recording);
  if (segments.empty()) {
    if (why) *why = o.recording + ": no MCAP file or folder of them";
    return false;
  }
  std::error_code ec;
  if (fs::exists(o.out, ec) && fs::equivalent(o.out, o.recording, ec)) {
    if (why) *why = "--out: " + o.out + " is the recording itself; give a new folder";
    return false;
  }
  if (!record::Segments(o.out).empty()) {
    if (why) *why = "--out: " + o.out + " already holds MCAP segments; give a new or empty folder";
    return false;
  }
  field::FieldLayout layout;
  try {
    layout = field::LoadFieldLayout(o.field_path);
  } catch (const util::ConfigError& e) {
    if (why) *why = e.what();
    return false;
  }
  const auto messages = record::ReadTopics(
      segments, {wire::kTopicFrame, wire::kTopicStatus, wire::kTopicBelief, wire::kTopicWorld, wire::kTopicTrack});

  record::RecorderOptions ro;
  ro.dir = o.out;
  ro.segment_seconds = o.segment_seconds;
  ro.mcap.compression = o.compression;
  record::Recorder recorder(ro);
  if (!recorder.Start(why)) return false;
  aggregator::RecorderSink sink(&recorder);
  std::map<PoseKey, Pose> recorded, refused;
  aggregator::IngestSinks sinks;
  sinks.record = [&](const std::string& topic, wire::SchemaId schema, int64_t log_ns, int64_t pub_ns, const std::string& bytes) {
    sink(topic, schema, log_ns, pub_ns, bytes);
    if (topic == wire::kTopicTrack) AddTrackPoses(bytes, &refused);
  };
  aggregator::IngestRouter router(layout, o.core, o.router, std::move(sinks));

  RefuseReport r;
  const int64_t period_ns = o.rate_hz > 0 ? static_cast<int64_t>(1e9 / o.rate_hz) : 0;
  int64_t next_tick = messages.empty() ? 0 : static_cast<int64_t>(messages.front().log_time_ns) + period_ns;
  for (const auto& m : messages) {
    const auto t = static_cast<int64_t>(m.log_time_ns);
    if (m.topic == wire::kTopicTrack) {
      AddTrackPoses(m.data, &recorded);
      continue;
    }
    if (m.topic == wire::kTopicWorld) {
      if (period_ns == 0) {
        router.Tick(t);
        ++r.ticks;
      }
      continue;
    }
    // Live, a tick at T follows the messages received up to T.
    for (; period_ns > 0 && next_tick < t; next_tick += period_ns) {
      router.Tick(next_tick);
      ++r.ticks;
    }
    router.Handle(m.topic, m.data, t);
    if (m.topic == wire::kTopicFrame) ++r.frames;
    if (m.topic == wire::kTopicStatus) ++r.statuses;
    if (m.topic == wire::kTopicBelief) ++r.beliefs;
  }
  // With --rate, the ticks after the last input up to the recording's end (its last message),
  // so the final world states and the events they raise (track_lost, zone_stale) are there too.
  const int64_t end_ns = messages.empty() ? 0 : static_cast<int64_t>(messages.back().log_time_ns);
  for (; period_ns > 0 && next_tick <= end_ns; next_tick += period_ns) {
    router.Tick(next_tick);
    ++r.ticks;
  }
  recorder.Close();
  r.ingest = router.summary();
  r.segments = recorder.segments();
  r.robots = Compare(recorded, refused);
  *report = r;
  return true;
}

void PrintRefuseReport(const RefuseOptions& o, const RefuseReport& r, FILE* out) {
  std::fprintf(out, "refuse: %s -> %s (%zu segment%s)\n", o.recording.c_str(), o.out.c_str(), r.segments.size(),
               r.segments.size() == 1 ? "" : "s");
  std::fprintf(out, "settings: %s\n", aggregator::DescribeAggregatorOptions(o.core).c_str());
  std::fprintf(out, "fed %zu frames, %zu statuses, %zu beliefs; %zu world ticks (%s)\n", r.frames, r.statuses, r.beliefs, r.ticks,
               o.rate_hz > 0 ? ("every " + std::to_string(1.0 / o.rate_hz) + " s").c_str() : "at the recorded instants");
  const auto& c = r.ingest.core;
  std::fprintf(out,
               "fusion: %llu detections, %llu applied (%llu down-weighted), %llu rejected, %llu too late, %llu unknown tags, "
               "%llu hand-overs, %llu field events; %llu malformed messages\n",
               static_cast<unsigned long long>(c.detections), static_cast<unsigned long long>(c.applied),
               static_cast<unsigned long long>(c.down_weighted), static_cast<unsigned long long>(c.rejected),
               static_cast<unsigned long long>(c.too_late), static_cast<unsigned long long>(c.unknown_robot),
               static_cast<unsigned long long>(c.handovers), static_cast<unsigned long long>(c.field_events),
               static_cast<unsigned long long>(r.ingest.malformed));
  std::fprintf(out, "birdseye/track poses, re-fused minus recorded:\n");
  std::fprintf(out, "  %-12s %9s %9s %9s %12s %12s %14s %14s\n", "robot", "recorded", "re-fused", "matched", "mean_m", "max_m",
               "mean_yaw_rad", "max_yaw_rad");
  for (const auto& d : r.robots) {
    std::fprintf(out, "  %-12s %9zu %9zu %9zu %12.3e %12.3e %14.3e %14.3e\n", d.robot.c_str(), d.recorded, d.refused, d.matched,
                 d.mean_m, d.max_m, d.mean_yaw_rad, d.max_yaw_rad);
  }
}

RefuseCommand::RefuseCommand(CLI::App* app) {
  command_ = app->add_subcommand("refuse", "re-run fusion on a recording's zone frames with other settings");
  command_->add_option("recording", options_.recording, "MCAP file or folder of segments")->required();
  command_->add_option("--field", options_.field_path, "field layout YAML the recording was made with")->required();
  command_->add_option("--out", options_.out, "folder for the re-fused recording")->required();
  command_->add_option("--rate", options_.rate_hz, "world-state ticks, Hz (0: at the recorded instants)")->capture_default_str();
  command_->add_option("--segment-seconds", options_.segment_seconds, "segment length of the new recording, s")->capture_default_str();
  record::AddCompressionFlag(command_, &options_.compression);
  command_->add_option("--scene-rate", options_.router.scene_rate_hz, "/map scene rate in the log, Hz")->capture_default_str();
  command_->add_option("--clock-warn", options_.router.clock_warn_ms, "warn when a node's clock is further off, ms")->capture_default_str();
  flags_ = std::make_unique<aggregator::AggregatorFlags>(command_, &options_.core);
}

RefuseCommand::~RefuseCommand() = default;

bool RefuseCommand::parsed() const { return command_->parsed(); }

int RefuseCommand::Run() {
  std::string why;
  try {
    flags_->ApplyFile();
  } catch (const util::ConfigError& e) {
    util::PrintError("birdseye-log", e.what());
    return 2;
  }
  if (!options_.Check(&why)) {
    util::PrintError("birdseye-log", why);
    return 2;
  }
  BE_LOG_INFO("birdseye-log: refuse recording={} field={} out={} rate={} segment-seconds={} compression={} scene-rate={} "
              "clock-warn={} {}",
              options_.recording, options_.field_path, options_.out, options_.rate_hz, options_.segment_seconds,
              record::FlagName(options_.compression),
              options_.router.scene_rate_hz, options_.router.clock_warn_ms, aggregator::DescribeAggregatorOptions(options_.core));
  RefuseReport report;
  if (!Refuse(options_, &report, &why)) {
    util::PrintError("birdseye-log", why);
    return 2;
  }
  PrintRefuseReport(options_, report, stdout);
  return 0;
}

}  // namespace birdseye::logtool
