#include "fleet/fleet.h"
#include "fleet/status_command.h"

#include <cmath>
#include <functional>
#include <limits>
#include <sstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

namespace birdseye::fleet {
namespace {

constexpr int64_t kSecond = 1'000'000'000;
constexpr int64_t kNow = 1000 * kSecond;  // the listener's clock when judging
const std::string kEndpoint = "tcp://laptop:5556";

messages::NodeStatus Healthy(const std::string& id) {
  messages::NodeStatus s;
  s.node_id = id;
  s.fps = 29.8;
  s.cpu_temperature_c = 61.5;
  s.camera_state = messages::CameraState::kOk;
  s.calibration_id = "cal-" + id;
  s.clock_offset_ns = 310'000;
  s.clock_rtt_ms = 0.4;
  s.version = "birdseye-node 0.1.0 (git 8242bbf)";
  s.uptime_s = 3725;
  s.config_source = "site";
  s.site_revision = "3f2a91c0d4e5";
  s.drift_tags = 12;
  s.drift_floor_mm = 0.8;
  s.drift_px = 0.21;
  s.drift_mm = 1.1;
  return s;
}

messages::ZoneHealth Zone(const std::string& id) {
  messages::ZoneHealth z;
  z.node_id = id;
  z.fps = 29.8;
  z.last_frame_ns = 5000 * kSecond - 30'000'000;  // 30 ms before the world's time
  z.calibration_id = "cal-" + id;
  z.frames = 1000;
  return z;
}

// Two healthy nodes, each heard 0.4 s ago, and a world heard 0.1 s ago listing both.
Heard Fleet() {
  Heard h;
  for (const char* id : {"zone1", "zone2"}) EXPECT_TRUE(h.Feed(Healthy(id), kNow - 400'000'000));
  messages::WorldState w;
  w.t_ns = 5000 * kSecond;  // the aggregator's clock: unrelated to the listener's
  w.aggregator_version = "birdseye-aggregator 0.1.0 (git 8242bbf)";
  w.zones = {Zone("zone1"), Zone("zone2")};
  h.Feed(w, kNow - 100'000'000);
  return h;
}

messages::NodeStatus& StatusOf(Heard* h, const std::string& id) { return h->statuses.at(id).status; }
messages::ZoneHealth& ZoneOf(Heard* h, const std::string& id) {
  for (auto& z : h->world->zones) {
    if (z.node_id == id) return z;
  }
  throw std::runtime_error("no zone " + id);
}

const NodeLine& Line(const FleetReport& r, const std::string& id) {
  for (const auto& n : r.nodes) {
    if (n.node_id == id) return n;
  }
  throw std::runtime_error("no line for " + id);
}

std::string Problems(const NodeLine& n) {
  std::string s;
  for (const auto& p : n.problems) s += "[" + p + "]";
  return s;
}

TEST(Judge, AHealthyFleetIsOk) {
  const FleetReport r = Judge(Fleet(), kNow, kEndpoint, {});
  EXPECT_EQ(r.verdict, Verdict::kOk) << r.summary;
  ASSERT_EQ(r.nodes.size(), 2u);
  EXPECT_EQ(r.nodes[0].node_id, "zone1");
  EXPECT_EQ(r.nodes[1].node_id, "zone2");
  for (const auto& n : r.nodes) {
    EXPECT_TRUE(n.ok()) << n.node_id << Problems(n);
    EXPECT_NEAR(n.last_seen_s, 0.4, 1e-9);
    ASSERT_TRUE(n.zone);
  }
  EXPECT_TRUE(r.heard);
  EXPECT_EQ(r.aggregator_version, "birdseye-aggregator 0.1.0 (git 8242bbf)");
  EXPECT_NEAR(r.aggregator_last_seen_s, 0.1, 1e-9);
  EXPECT_EQ(r.summary, "2 nodes, all OK");
}

// Every exit-1 reason alone: one change to a healthy fleet makes zone2 (and only zone2) bad with
// exactly one problem that names it.
struct BadCase {
  std::string name;
  std::function<void(Heard*)> spoil;
  std::string problem;  // a part of the one problem expected
};

TEST(Judge, EachReasonAloneMakesOnlyThatNodeBad) {
  const std::vector<BadCase> cases = {
      {"status older than the stale time", [](Heard* h) { h->statuses.at("zone2").received_ns = kNow - 3'500'000'000; },
       "stale: no status for 3.5 s"},
      {"ZoneHealth.stale",
       [](Heard* h) {
         ZoneOf(h, "zone2").stale = true;
         ZoneOf(h, "zone2").last_frame_ns = h->world->t_ns - 2'400'000'000;
       },
       "stale: no frame at the aggregator for 2.5 s"},  // 2.4 s old in a world heard 0.1 s ago
      {"camera-only (statuses, never a frame, no config)",
       [](Heard* h) {
         StatusOf(h, "zone2").config_source = "";
         StatusOf(h, "zone2").calibration_id = "";
         ZoneOf(h, "zone2").stale = true;
         ZoneOf(h, "zone2").frames = 0;
         ZoneOf(h, "zone2").last_frame_ns = 0;
       },
       "camera-only: no zone yet"},
      {"ZoneHealth.degraded",
       [](Heard* h) {
         ZoneOf(h, "zone2").degraded = true;
         ZoneOf(h, "zone2").drift_floor_mm = 4.2;
       },
       "moved: camera_moved raised, floor drift 4.2 mm"},
      {"drift past the threshold", [](Heard* h) { StatusOf(h, "zone2").drift_floor_mm = 3.4; },
       "moved: floor drift 3.4 mm > 3.0 mm (12 tags)"},
      {"another git id", [](Heard* h) { StatusOf(h, "zone2").version = "birdseye-node 0.1.0 (git 1234abc)"; },
       "version: 0.1.0 (git 1234abc), the aggregator runs 0.1.0 (git 8242bbf)"},
      {"another version number", [](Heard* h) { StatusOf(h, "zone2").version = "birdseye-node 0.2.0 (git 8242bbf)"; },
       "version: 0.2.0 (git 8242bbf)"},
      {"a dirty build of the same commit", [](Heard* h) { StatusOf(h, "zone2").version = "birdseye-node 0.1.0 (git 8242bbf-dirty)"; },
       "version: 0.1.0 (git 8242bbf-dirty)"},
      {"no version", [](Heard* h) { StatusOf(h, "zone2").version = ""; }, "version: none reported"},
      {"an unreadable version", [](Heard* h) { StatusOf(h, "zone2").version = "node build 7"; }, "version: unreadable 'node build 7'"},
      {"config_error in the status",
       [](Heard* h) { StatusOf(h, "zone2").config_error = "zones/zone2.yaml: camera.fx: expected a number"; },
       "config refused: zones/zone2.yaml: camera.fx: expected a number"},
      {"config_error in ZoneHealth only", [](Heard* h) { ZoneOf(h, "zone2").config_error = "field.yaml: tags: 7 twice"; },
       "config refused: field.yaml: tags: 7 twice"},
      {"camera reopening",
       [](Heard* h) {
         StatusOf(h, "zone2").camera_state = messages::CameraState::kReopening;
         StatusOf(h, "zone2").source_error = "libcamerasrc: no camera";
       },
       "camera: reopening (libcamerasrc: no camera)"},
      {"camera without frames", [](Heard* h) { StatusOf(h, "zone2").camera_state = messages::CameraState::kNoFrames; },
       "camera: no_frames"},
      {"camera state unknown", [](Heard* h) { StatusOf(h, "zone2").camera_state = messages::CameraState::kUnknown; },
       "camera: unknown"},
  };
  for (const auto& c : cases) {
    Heard h = Fleet();
    c.spoil(&h);
    const FleetReport r = Judge(h, kNow, kEndpoint, {});
    EXPECT_EQ(r.verdict, Verdict::kBad) << c.name;
    EXPECT_TRUE(Line(r, "zone1").ok()) << c.name << Problems(Line(r, "zone1"));
    const auto& bad = Line(r, "zone2");
    ASSERT_EQ(bad.problems.size(), 1u) << c.name << Problems(bad);
    EXPECT_NE(bad.problems[0].find(c.problem), std::string::npos) << c.name << ": " << bad.problems[0];
    EXPECT_EQ(r.summary, "1 of 2 nodes bad: zone2") << c.name;
    // The reason is on the node's own line of the table.
    std::istringstream text(ToText(r));
    std::string line;
    bool found = false;
    while (std::getline(text, line)) {
      if (line.rfind("zone2 ", 0) == 0) found = line.find(bad.problems[0]) != std::string::npos;
    }
    EXPECT_TRUE(found) << c.name << "\n" << ToText(r);
  }
}

TEST(Judge, DriftUnderTheThresholdOrNotMeasuredIsOk) {
  Heard h = Fleet();
  StatusOf(&h, "zone1").drift_floor_mm = 2.9;
  StatusOf(&h, "zone2").drift_floor_mm = 50;
  StatusOf(&h, "zone2").drift_tags = 0;  // not measured: the figures mean nothing
  EXPECT_EQ(Judge(h, kNow, kEndpoint, {}).verdict, Verdict::kOk);
  StatusOf(&h, "zone1").drift_floor_mm = 5;
  VerdictOptions loose;
  loose.moved_threshold_mm = 6;
  EXPECT_EQ(Judge(h, kNow, kEndpoint, loose).verdict, Verdict::kOk) << "--moved-threshold 6";
  EXPECT_EQ(Judge(h, kNow, kEndpoint, {}).verdict, Verdict::kBad);
}

TEST(Judge, StaleTimeIsAnOption) {
  Heard h = Fleet();
  h.statuses.at("zone2").received_ns = kNow - 4 * kSecond;
  h.world_received_ns = h.last_received_ns = kNow;
  VerdictOptions o;
  o.stale_after_s = 5;
  EXPECT_EQ(Judge(h, kNow, kEndpoint, o).verdict, Verdict::kOk);
  o.stale_after_s = 3.9;
  EXPECT_EQ(Judge(h, kNow, kEndpoint, o).verdict, Verdict::kBad);
}

TEST(Judge, ZonesTheAggregatorKnowsButNeverHeardAreListedSilentAndStale) {
  Heard h = Fleet();
  messages::ZoneHealth z3 = Zone("zone3");
  z3.stale = true;
  z3.fps = 0;
  z3.last_frame_ns = h.world->t_ns - 7 * kSecond;
  h.world->zones.push_back(z3);
  messages::ZoneHealth z4 = Zone("zone4");  // known, but never delivered a frame
  z4.stale = true;
  z4.last_frame_ns = 0;
  z4.frames = 0;
  h.world->zones.push_back(z4);
  const FleetReport r = Judge(h, kNow, kEndpoint, {});
  EXPECT_EQ(r.verdict, Verdict::kBad);
  ASSERT_EQ(r.nodes.size(), 4u);
  const auto& silent = Line(r, "zone3");
  EXPECT_FALSE(silent.status);
  ASSERT_EQ(silent.problems.size(), 1u) << Problems(silent);
  EXPECT_EQ(silent.problems[0], "stale: no status heard, no frame at the aggregator for 7.1 s");
  EXPECT_NEAR(silent.last_seen_s, 7.1, 1e-9);
  const auto& never = Line(r, "zone4");
  EXPECT_TRUE(std::isnan(never.last_seen_s));
  EXPECT_EQ(never.problems[0], "stale: no status heard, no frame at the aggregator yet");
  EXPECT_EQ(r.summary, "2 of 4 nodes bad: zone3, zone4");
  const std::string text = ToText(r);
  EXPECT_NE(text.find("never"), std::string::npos) << text;
  EXPECT_NE(text.find("cal-zone3"), std::string::npos) << "the calibration the aggregator knows\n" << text;
}

TEST(Judge, ANodeHeardButNotInTheWorldIsListed) {
  Heard h = Fleet();
  h.Feed(Healthy("zone9"), kNow - 200'000'000);
  const FleetReport r = Judge(h, kNow, kEndpoint, {});
  EXPECT_EQ(r.verdict, Verdict::kOk);
  EXPECT_FALSE(Line(r, "zone9").zone);
}

TEST(Judge, NothingHeardIsUnreachableNamingTheEndpoint) {
  const FleetReport r = Judge(Heard{}, kNow, kEndpoint, {});
  EXPECT_EQ(r.verdict, Verdict::kUnreachable);
  EXPECT_FALSE(r.heard);
  EXPECT_TRUE(r.nodes.empty());
  EXPECT_NE(r.summary.find("nothing heard from tcp://laptop:5556"), std::string::npos) << r.summary;
}

TEST(Judge, AnAggregatorSilentForLongerThanTheStaleTimeIsUnreachable) {
  // --watch: heard once, then the aggregator went away.
  const Heard h = Fleet();
  const FleetReport r = Judge(h, kNow + 10 * kSecond, kEndpoint, {});
  EXPECT_EQ(r.verdict, Verdict::kUnreachable);
  EXPECT_NE(r.summary.find("for 10.1 s"), std::string::npos) << r.summary;
  EXPECT_EQ(r.nodes.size(), 2u) << "the last known nodes are still listed";
}

TEST(Judge, StatusesWithoutAWorldSkipTheVersionCheck) {
  Heard h;
  auto s = Healthy("zone1");
  s.version = "birdseye-node 9.9.9 (git ffffff0)";
  h.Feed(s, kNow);
  const FleetReport r = Judge(h, kNow, kEndpoint, {});
  EXPECT_EQ(r.verdict, Verdict::kOk) << Problems(r.nodes.at(0));
  EXPECT_NE(ToText(r).find("version unknown"), std::string::npos) << ToText(r);
}

TEST(Heard, AStatusWithoutNodeIdIsRefused) {
  Heard h;
  messages::NodeStatus s;
  EXPECT_FALSE(h.Feed(s, kNow));
  EXPECT_TRUE(h.statuses.empty());
  EXPECT_EQ(h.messages, 0u);
}

TEST(Version, ParsesVersionLines) {
  const auto v = ParseVersion("birdseye-node 0.1.0 (git 8242bbf)");
  ASSERT_TRUE(v);
  EXPECT_EQ(v->program, "birdseye-node");
  EXPECT_EQ(v->number, "0.1.0");
  EXPECT_EQ(v->git, "8242bbf");
  const auto plain = ParseVersion("birdseye-aggregator 0.1.0");
  ASSERT_TRUE(plain);
  EXPECT_EQ(plain->git, "");
  EXPECT_EQ(ToString(*plain), "0.1.0");
  EXPECT_EQ(ParseVersion("birdseye-node 0.1.0 (git 8242bbf-dirty)")->git, "8242bbf-dirty");
  for (const char* bad : {"", "birdseye-node", "birdseye-node (git 8242bbf)", "birdseye-node 0.1.0 (git )", "birdseye-node 0.1.0 extra"}) {
    EXPECT_FALSE(ParseVersion(bad)) << bad;
  }
  EXPECT_TRUE(SameBuild(*ParseVersion("birdseye-node 0.1.0 (git 8242bbf)"), *ParseVersion("birdseye-aggregator 0.1.0 (git 8242bbf)")));
  EXPECT_FALSE(SameBuild(*ParseVersion("birdseye-node 0.1.0"), *ParseVersion("birdseye-aggregator 0.1.0 (git 8242bbf)")));
}

TEST(ToText, HeaderTableAndVerdict) {
  Heard h = Fleet();
  StatusOf(&h, "zone2").cpu_temperature_c = std::numeric_limits<double>::quiet_NaN();
  const std::string text = ToText(Judge(h, kNow, kEndpoint, {}));
  std::istringstream in(text);
  std::vector<std::string> lines;
  for (std::string l; std::getline(in, l);) lines.push_back(l);
  ASSERT_EQ(lines.size(), 5u) << text;  // header, column titles, two nodes, verdict
  EXPECT_EQ(lines[0], "aggregator tcp://laptop:5556: birdseye-aggregator 0.1.0 (git 8242bbf), last heard 0.1 s ago");
  EXPECT_EQ(lines[1].rfind("node ", 0), 0u) << lines[1];
  for (const char* v : {"0.1.0 8242bbf", "1h02m", "29.8", "61.5", "+0.31", "0.4", "cal-zone1", "0.8mm 0.21px 12t", "site 3f2a91c0",
                        " ok"}) {
    EXPECT_NE(lines[2].find(v), std::string::npos) << "'" << v << "' in " << lines[2];
  }
  EXPECT_EQ(lines[4], "verdict: 2 nodes, all OK");
}

TEST(ToJson, OneObjectWithNodesAndVerdict) {
  Heard h = Fleet();
  StatusOf(&h, "zone1").cpu_temperature_c = std::numeric_limits<double>::quiet_NaN();
  StatusOf(&h, "zone2").drift_tags = 0;
  StatusOf(&h, "zone2").clock_offset_ns = 0;
  ZoneOf(&h, "zone2").degraded = true;
  const std::string text = ToJson(Judge(h, kNow, kEndpoint, {}));
  EXPECT_EQ(text.find('\n'), std::string::npos) << "one line";
  const auto j = nlohmann::json::parse(text);
  EXPECT_EQ(j["aggregator"]["endpoint"], kEndpoint);
  EXPECT_EQ(j["aggregator"]["version"], "birdseye-aggregator 0.1.0 (git 8242bbf)");
  EXPECT_EQ(j["aggregator"]["heard"], true);
  ASSERT_EQ(j["nodes"].size(), 2u);
  const auto& z1 = j["nodes"][0];
  EXPECT_EQ(z1["node_id"], "zone1");
  EXPECT_EQ(z1["ok"], true);
  EXPECT_TRUE(z1["cpu_temperature_c"].is_null()) << "NaN is unknown";
  EXPECT_DOUBLE_EQ(z1["uptime_s"].get<double>(), 3725);
  EXPECT_DOUBLE_EQ(z1["clock_offset_ms"].get<double>(), 0.31);
  EXPECT_DOUBLE_EQ(z1["drift"]["floor_mm"].get<double>(), 0.8);
  EXPECT_EQ(z1["drift"]["tags"], 12);
  EXPECT_EQ(z1["camera_state"], "ok");
  EXPECT_EQ(z1["config_source"], "site");
  EXPECT_EQ(z1["reregistrations"], 0);
  EXPECT_EQ(z1["bad_frames"], 0);
  const auto& z2 = j["nodes"][1];
  EXPECT_EQ(z2["ok"], false);
  EXPECT_EQ(z2["degraded"], true);
  EXPECT_TRUE(z2["drift"].is_null()) << "not measured";
  EXPECT_TRUE(z2["clock_offset_ms"].is_null()) << "0 is unknown";
  ASSERT_EQ(z2["problems"].size(), 1u);
  EXPECT_EQ(j["verdict"]["exit"], 1);
  EXPECT_EQ(j["verdict"]["ok"], false);
  EXPECT_EQ(j["verdict"]["summary"], "1 of 2 nodes bad: zone2");

  const auto none = nlohmann::json::parse(ToJson(Judge(Heard{}, kNow, kEndpoint, {})));
  EXPECT_EQ(none["verdict"]["exit"], 2);
  EXPECT_TRUE(none["nodes"].empty());
  EXPECT_TRUE(none["aggregator"]["last_seen_s"].is_null());
}

TEST(FormatUptime, Units) {
  EXPECT_EQ(FormatUptime(42.9), "42s");
  EXPECT_EQ(FormatUptime(185), "3m05s");
  EXPECT_EQ(FormatUptime(3725), "1h02m");
  EXPECT_EQ(FormatUptime(2 * 86400 + 3 * 3600 + 59), "2d03h");
  EXPECT_EQ(FormatUptime(-1), "-");
  EXPECT_EQ(FormatUptime(std::numeric_limits<double>::quiet_NaN()), "-");
}

TEST(VerdictOptions, CheckNamesTheOption) {
  std::string why;
  EXPECT_TRUE(VerdictOptions{}.Check(&why));
  VerdictOptions o;
  o.stale_after_s = 0;
  EXPECT_FALSE(o.Check(&why));
  EXPECT_NE(why.find("--stale-after"), std::string::npos) << why;
  o = {};
  o.moved_threshold_mm = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(o.Check(&why));
  EXPECT_NE(why.find("--moved-threshold"), std::string::npos) << why;
}

TEST(StatusOptions, CheckNamesTheOption) {
  std::string why;
  EXPECT_TRUE(StatusOptions{}.Check(&why)) << why;
  const std::vector<std::pair<std::function<void(StatusOptions*)>, std::string>> bad = {
      {[](StatusOptions* o) { o->aggregator = ""; }, "--aggregator"},
      {[](StatusOptions* o) { o->listen_s = 0; }, "--listen"},
      {[](StatusOptions* o) { o->listen_s = std::numeric_limits<double>::infinity(); }, "--listen"},
      {[](StatusOptions* o) { o->interval_s = -1; }, "--interval"},
      {[](StatusOptions* o) { o->verdict.stale_after_s = -3; }, "--stale-after"},
  };
  for (const auto& [spoil, option] : bad) {
    StatusOptions o;
    spoil(&o);
    EXPECT_FALSE(o.Check(&why)) << option;
    EXPECT_EQ(why.rfind(option, 0), 0u) << why;
  }
}

}  // namespace
}  // namespace birdseye::fleet
