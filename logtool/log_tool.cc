#include "logtool/log_tool.h"

#include <memory>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <stdexcept>
#include <thread>

#include <CLI/CLI.hpp>
#include <zmq.hpp>

#include "core/record/log_reader.h"
#include "core/record/mcap.h"
#include "core/util/logging.h"
#include "core/util/tool_main.h"
#include "core/wire/wire.h"
#include "logtool/refuse.h"
#include "net/authorizer.h"
#include "net/security.h"
#include "core/util/config_error.h"

namespace birdseye::logtool {

namespace fs = std::filesystem;

std::vector<std::string> Segments(const std::string& path) { return record::Segments(path); }

bool ReplayOptions::Check(std::string* why) const {
  auto fail = [why](const std::string& reason) { return util::Reject(why, reason); };
  if (!(speed > 0 && std::isfinite(speed))) return fail("--speed must be a positive factor");
  if (endpoint.empty()) return fail("--publish: give an endpoint, e.g. tcp://*:5556");
  if (secret_key.empty() && !authorized.empty()) return fail("--authorized: given without --secret-key");
  return true;
}

bool ExportOptions::Check(std::string* why) const {
  auto fail = [why](const std::string& reason) { return util::Reject(why, reason); };
  if (format != "tum" && format != "euroc" && format != "csv") return fail("--format: expected tum, euroc or csv, got '" + format + "'");
  if (!ParsePoseSource(source)) return fail("--source: expected world, track or belief, got '" + source + "'");
  if (out.empty()) return fail("--out: give the output file");
  return true;
}

std::string ToString(PoseSource source) {
  switch (source) {
    case PoseSource::kWorld: return "world";
    case PoseSource::kTrack: return "track";
    case PoseSource::kBelief: return "belief";
  }
  return "unknown";
}

std::optional<PoseSource> ParsePoseSource(const std::string& name) {
  for (PoseSource s : {PoseSource::kWorld, PoseSource::kTrack, PoseSource::kBelief}) {
    if (ToString(s) == name) return s;
  }
  return std::nullopt;
}

std::vector<PoseSample> ReadPoses(const std::vector<std::string>& segments, uint64_t* errors, PoseSource source) {
  // World states and track updates share a message type; beliefs carry one robot's own pose.
  const char* topic = source == PoseSource::kTrack    ? wire::kTopicTrack
                      : source == PoseSource::kBelief ? wire::kTopicBelief
                                                      : wire::kTopicWorld;
  std::vector<PoseSample> out;
  std::string why;
  for (const auto& m : record::ReadTopics(segments, {topic})) {
    if (source == PoseSource::kBelief) {
      const auto b = wire::DecodeBelief(m.data, &why);
      if (!b) {
        ++*errors;
        continue;
      }
      if (!b->has_pose) continue;
      messages::Track t;
      t.robot = b->robot;
      t.x = b->x;
      t.y = b->y;
      t.yaw = b->yaw;
      out.push_back({b->Time(), b->robot, t});
      continue;
    }
    const auto w = wire::DecodeWorldState(m.data, &why);
    if (!w) {
      ++*errors;
      continue;
    }
    for (const auto& t : w->tracks) {
      if (t.state == messages::TrackState::kConfirmed || t.state == messages::TrackState::kCoasting) out.push_back({w->t_ns, t.robot, t});
    }
  }
  std::stable_sort(out.begin(), out.end(), [](const PoseSample& a, const PoseSample& b) { return a.t_ns < b.t_ns; });
  return out;
}

bool Export(const std::vector<PoseSample>& samples, const std::string& format, const std::string& robot,
            const std::string& out, std::string* why) {
  std::set<std::string> robots;
  for (const auto& s : samples) robots.insert(s.robot);
  if (format != "tum" && format != "euroc" && format != "csv") {
    if (why) *why = "--format: expected tum, euroc or csv, got '" + format + "'";
    return false;
  }
  if (format != "csv" && robot.empty()) {
    std::string list;
    for (const auto& r : robots) list += (list.empty() ? "" : ", ") + r;
    if (why) *why = "--robot is required for " + format + " (one trajectory per file); robots in the log: " + list;
    return false;
  }
  if (!robot.empty() && !robots.count(robot)) {
    if (why) *why = "--robot: no confirmed track of '" + robot + "' in the log";
    return false;
  }
  std::ofstream f(out);
  if (!f) {
    if (why) *why = out + ": cannot open for writing";
    return false;
  }
  f.precision(9);
  f << std::fixed;
  if (format == "euroc") f << "#timestamp [ns],p_RS_R_x [m],p_RS_R_y [m],p_RS_R_z [m],q_RS_w [],q_RS_x [],q_RS_y [],q_RS_z []\n";
  if (format == "csv") f << "t_s,robot,x_m,y_m,yaw_rad,vx_mps,vy_mps,yaw_rate_radps,cov_xx,cov_xy,cov_yy,yaw_var,state\n";
  size_t written = 0;
  for (size_t i = 0; i < samples.size(); ++i) {
    const auto& s = samples[i];
    if (!robot.empty() && s.robot != robot) continue;
    const auto& t = s.track;
    const double qz = std::sin(t.yaw / 2), qw = std::cos(t.yaw / 2);
    if (format == "tum") {
      f << s.t_ns * 1e-9 << " " << t.x << " " << t.y << " " << 0.0 << " " << 0.0 << " " << 0.0 << " " << qz << " " << qw << "\n";
    } else if (format == "euroc") {
      f << s.t_ns << "," << t.x << "," << t.y << "," << 0.0 << "," << qw << "," << 0.0 << "," << 0.0 << "," << qz << "\n";
    } else {
      f << s.t_ns * 1e-9 << "," << t.robot << "," << t.x << "," << t.y << "," << t.yaw << "," << t.vx << "," << t.vy << ","
        << t.yaw_rate << "," << t.cov_xy(0, 0) << "," << t.cov_xy(0, 1) << "," << t.cov_xy(1, 1) << "," << t.yaw_var << ","
        << messages::ToString(t.state) << "\n";
    }
    ++written;
  }
  std::printf("wrote %zu poses to %s\n", written, out.c_str());
  return true;
}

namespace {

int Info(const std::string& path) {
  const auto segments = Segments(path);
  if (segments.empty()) {
    util::PrintError("birdseye-log", path + ": no MCAP file or folder of them");
    return 2;
  }
  std::map<std::string, uint64_t> topics;
  uint64_t first = UINT64_MAX, last = 0;
  for (const auto& s : segments) {
    const auto c = record::ReadMcap(s, false);
    uint64_t n = 0;
    for (const auto& m : c.messages) {
      const auto ch = c.channels.find(m.channel_id);
      ++topics[ch == c.channels.end() ? "?" : ch->second.topic];
      first = std::min(first, m.log_time_ns);
      last = std::max(last, m.log_time_ns);
      ++n;
    }
    std::printf("%s: %llu messages, %s\n", s.c_str(), static_cast<unsigned long long>(n),
                c.complete ? "complete" : ("incomplete: " + c.error).c_str());
  }
  if (first != UINT64_MAX) std::printf("span %.3f s\n", (last - first) * 1e-9);
  for (const auto& [t, n] : topics) std::printf("  %-32s %llu\n", t.c_str(), static_cast<unsigned long long>(n));
  return 0;
}

int Replay(const std::string& path, const ReplayOptions& o) {
  const double speed = o.speed;
  const std::string& endpoint = o.endpoint;
  const auto segments = Segments(path);
  if (segments.empty()) {
    util::PrintError("birdseye-log", path + ": no MCAP file or folder of them");
    return 2;
  }
  zmq::context_t ctx;
  zmq::socket_t pub(ctx, zmq::socket_type::pub);
  pub.set(zmq::sockopt::linger, 1000);
  // Keyed like an aggregator: subscribers keep their --secret-key and --aggregator-key.
  std::unique_ptr<net::Authorizer> authorizer;
  try {
    const net::Curve curve = net::LoadServerKey(o.secret_key);
    if (!o.authorized.empty()) authorizer = std::make_unique<net::Authorizer>(&ctx, net::AuthorizerOptions{o.authorized});
    net::Secure(&pub, net::SocketKind::kRequest, curve);
  } catch (const util::ConfigError& e) {  // the key file
    std::fprintf(stderr, "birdseye-log: error: --secret-key: %s\n", e.what());
    return 2;
  } catch (const std::invalid_argument& e) {  // the --authorized folder
    std::fprintf(stderr, "birdseye-log: error: %s\n", e.what());
    return 2;
  }
  try {
    pub.bind(endpoint);
  } catch (const zmq::error_t& e) {
    util::PrintError("birdseye-log", endpoint + ": cannot bind: " + e.what());
    return 2;
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(300));  // let subscribers connect
  const std::set<std::string> live_topics = {wire::kTopicWorld, wire::kTopicEvent, wire::kTopicTrack, wire::kTopicBelief};
  uint64_t sent = 0;
  const auto wall0 = std::chrono::steady_clock::now();
  uint64_t log0 = 0;
  for (size_t i = 0; i < segments.size(); ++i) {
    const auto c = record::ReadMcap(segments[i]);
    for (const auto& m : c.messages) {
      const auto ch = c.channels.find(m.channel_id);
      if (ch == c.channels.end() || !live_topics.count(ch->second.topic)) continue;
      if (log0 == 0) log0 = m.log_time_ns;
      const auto due = wall0 + std::chrono::nanoseconds(static_cast<int64_t>((m.log_time_ns - log0) / speed));
      std::this_thread::sleep_until(due);
      pub.send(zmq::buffer(ch->second.topic), zmq::send_flags::sndmore);
      pub.send(zmq::buffer(m.data));
      ++sent;
    }
    std::fprintf(stderr, "\rreplayed %zu/%zu segments, %llu messages", i + 1, segments.size(), static_cast<unsigned long long>(sent));
  }
  std::fprintf(stderr, "\n");
  return 0;
}

}  // namespace

namespace {
int Events(const std::vector<std::string>& segments, const std::vector<std::string>& kinds, const std::string& csv_out) {
  std::string why;
  std::vector<messages::Event> events;
  uint64_t bad = 0;
  for (const auto& m : record::ReadTopics(segments, {wire::kTopicEvent})) {
    const auto e = wire::DecodeEvent(m.data, &why);
    if (!e) {
      ++bad;
      continue;
    }
    if (kinds.empty() || std::find(kinds.begin(), kinds.end(), messages::KindName(*e)) != kinds.end()) events.push_back(*e);
  }
  std::stable_sort(events.begin(), events.end(), [](const auto& a, const auto& b) { return a.t_ns < b.t_ns; });
  const int64_t t0 = events.empty() ? 0 : events.front().t_ns;
  std::map<std::string, int> counts;
  for (const auto& e : events) {
    std::printf("%10.3f  %-13s %-8s %s\n", (e.t_ns - t0) * 1e-9, messages::KindName(e).c_str(), e.subject.c_str(), e.detail.c_str());
    ++counts[messages::KindName(e)];
  }
  std::printf("%zu events:", events.size());
  for (const auto& [k, n] : counts) std::printf(" %s %d", k.c_str(), n);
  std::printf("\n");
  if (bad) std::fprintf(stderr, "warning: %llu event messages did not decode\n", static_cast<unsigned long long>(bad));
  if (!csv_out.empty()) {
    std::ofstream f(csv_out);
    f << "t_ns,kind,subject,other,value,detail\n";
    for (const auto& e : events) {
      std::string detail = e.detail;
      std::replace(detail.begin(), detail.end(), ',', ';');
      f << e.t_ns << "," << messages::KindName(e) << "," << e.subject << "," << e.other << "," << e.value << "," << detail << "\n";
    }
    if (!f) {
      util::PrintError("birdseye-log", csv_out + ": cannot write");
      return 2;
    }
  }
  return 0;
}
}  // namespace

int RunLogTool(int argc, char** argv) {
  CLI::App app{"birdseye-log: inspect, replay and export birdseye MCAP recordings"};
  app.require_subcommand(1);
  app.fallthrough();  // --log-level also after the subcommand
  std::string file, log_level = "info";
  app.add_option("--log-level", log_level, "trace, debug, info, warn, error, off")->capture_default_str();
  auto* info = app.add_subcommand("info", "segments, completeness, time span and messages per topic");
  info->add_option("file", file, "MCAP file or folder of segments")->required();
  ReplayOptions ro;
  auto* replay = app.add_subcommand("replay", "republish world state, tracks and events at log pace");
  replay->add_option("file", file, "MCAP file or folder of segments")->required();
  replay->add_option("--speed", ro.speed, "playback speed factor")->capture_default_str();
  replay->add_option("--publish", ro.endpoint, "PUB endpoint (bound)")->capture_default_str();
  replay->add_option("--secret-key", ro.secret_key, "serve CURVE with this secret key (an aggregator's: viewers keep their --aggregator-key)");
  replay->add_option("--authorized", ro.authorized, "with --secret-key: admit only the keys of this folder (else any CURVE client)");
  std::vector<std::string> kinds;
  std::string csv_out;
  auto* events = app.add_subcommand("events", "the recorded events (hand-overs, zones, regions, line crossings, contacts)");
  events->add_option("file", file, "MCAP file or folder of segments")->required();
  events->add_option("--kind", kinds, "only these kinds (repeatable), e.g. line_cross");
  events->add_option("--csv", csv_out, "also write them as CSV here");
  ExportOptions eo;
  auto* exp = app.add_subcommand("export", "robot trajectories as TUM, EuRoC or CSV");
  exp->add_option("--source", eo.source, "world (30 Hz world states), track (fused at capture instants) or belief (robots' own)")
      ->capture_default_str();
  exp->add_option("file", file, "MCAP file or folder of segments")->required();
  exp->add_option("--format", eo.format, "tum, euroc or csv")->required();
  exp->add_option("--robot", eo.robot, "robot name (required for tum and euroc)");
  exp->add_option("--out", eo.out, "output file")->required();
  RefuseCommand refuse(&app);
  return util::RunTool(app, argc, argv, "birdseye-log", log_level, [&] {
    std::string why;
    if (refuse.parsed()) return refuse.Run();
    if (*info) {
      BE_LOG_INFO("birdseye-log: info file={}", file);
      return Info(file);
    }
    if (*replay) {
      if (!ro.Check(&why)) throw std::invalid_argument(why);
      BE_LOG_INFO("birdseye-log: replay file={} speed={} publish={}", file, ro.speed, ro.endpoint);
      return Replay(file, ro);
    }
    if (*exp && !eo.Check(&why)) throw std::invalid_argument(why);
    const auto segments = Segments(file);
    if (segments.empty()) throw std::invalid_argument(file + ": no MCAP file or folder of them");
    if (*events) {
      std::string list;
      for (const auto& k : kinds) {
        if (!messages::EventKindFromString(k)) {
          std::string known;
          for (auto kind : messages::kAllEventKinds) known += (known.empty() ? "" : ", ") + messages::ToString(kind);
          throw std::invalid_argument("--kind: unknown event kind '" + k + "', expected one of " + known);
        }
        list += (list.empty() ? "" : ",") + k;
      }
      BE_LOG_INFO("birdseye-log: events file={} kinds={} csv={}", file, list.empty() ? "(all)" : list, csv_out.empty() ? "-" : csv_out);
      return Events(segments, kinds, csv_out);
    }
    BE_LOG_INFO("birdseye-log: export file={} format={} robot={} source={} out={}", file, eo.format, eo.robot.empty() ? "(all)" : eo.robot,
                eo.source, eo.out);
    uint64_t errors = 0;
    const auto samples = ReadPoses(segments, &errors, *ParsePoseSource(eo.source));  // checked above
    if (errors) std::fprintf(stderr, "warning: %llu world-state messages did not decode\n", static_cast<unsigned long long>(errors));
    if (!Export(samples, eo.format, eo.robot, eo.out, &why)) throw std::invalid_argument(why);
    return 0;
  });
}

}  // namespace birdseye::logtool
