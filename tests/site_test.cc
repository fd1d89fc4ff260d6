// The site folder end to end, with real processes on loopback: birdseye-aggregator --site DIR
// serves a simulated world's field and zone to a birdseye-node started with only --aggregator
// and --node-id. Checked against the simulator's truth: the aggregator tracks the robots; the
// zone file edited on the aggregator's side (the camera moved 5 cm along x) moves the node's
// output by 5 cm within 5 s; a broken edit is refused and reported (events, NodeStatus) with
// the output unchanged; a node restarted while the aggregator is down runs from its cache.
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <thread>

#include <gtest/gtest.h>
#include <zmq.hpp>

#include "core/field/field_layout.h"
#include "core/util/clock.h"
#include "core/util/process.h"
#include "core/vision/zone.h"
#include "core/wire/wire.h"
#include "sim/world.h"
#include "tests/shell.h"

namespace birdseye {
namespace {

namespace fs = std::filesystem;
using birdseye::testing_util::Bin;
using birdseye::testing_util::ReadFile;

// What the test hears: the aggregator's PUB (tracks, events, statuses) and the node's PUB
// (its zone frames), each decoded and kept with its receipt time.
class Listener {
 public:
  Listener() : aggregator_(context_, zmq::socket_type::sub), node_(context_, zmq::socket_type::sub) {
    for (auto* s : {&aggregator_, &node_}) {
      s->set(zmq::sockopt::linger, 0);
      s->set(zmq::sockopt::subscribe, "");
    }
  }
  void ConnectAggregator(const std::string& endpoint) { aggregator_.connect(endpoint); }
  void ConnectNode(const std::string& endpoint) { node_.connect(endpoint); }
  // Takes what arrives for `seconds`, or until done() is true.
  void Listen(double seconds, const std::function<bool()>& done = [] { return false; }) {
    const int64_t until = util::WallNs() + static_cast<int64_t>(seconds * 1e9);
    zmq::pollitem_t items[] = {{aggregator_.handle(), 0, ZMQ_POLLIN, 0}, {node_.handle(), 0, ZMQ_POLLIN, 0}};
    while (util::WallNs() < until && !done()) {
      zmq::poll(items, 2, std::chrono::milliseconds(20));
      for (auto* s : {&aggregator_, &node_}) Drain(s);
    }
  }
  std::vector<std::pair<int64_t, messages::ZoneFrame>> frames;  // receipt time, frame
  std::vector<messages::WorldState> tracks;                     // birdseye/track
  std::vector<messages::Event> events;
  std::vector<messages::NodeStatus> statuses;

 private:
  void Drain(zmq::socket_t* s) {
    std::string why;
    for (;;) {
      zmq::message_t topic, body;
      if (!s->recv(topic, zmq::recv_flags::dontwait)) return;
      if (!topic.more() || !s->recv(body, zmq::recv_flags::dontwait)) continue;
      const std::string t = topic.to_string(), b = body.to_string();
      if (t == wire::kTopicFrame) {
        if (auto f = wire::DecodeZoneFrame(b, &why)) frames.emplace_back(util::WallNs(), *f);
      } else if (t == wire::kTopicTrack) {
        if (auto w = wire::DecodeWorldState(b, &why)) tracks.push_back(*w);
      } else if (t == wire::kTopicEvent) {
        if (auto e = wire::DecodeEvent(b, &why)) events.push_back(*e);
      } else if (t == wire::kTopicStatus) {
        if (auto st = wire::DecodeNodeStatus(b, &why)) statuses.push_back(*st);
      }
    }
  }
  zmq::context_t context_;
  zmq::socket_t aggregator_, node_;
};

class SiteTest : public testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::path(testing::TempDir()) / "birdseye_site_test";
    fs::remove_all(dir_);
    fs::create_directories(dir_ / "site/zones");
    // A one-camera world; the site's zone is the camera's true mounting, so the node's output is
    // the truth (to a millimetre) until the file is edited.
    sim::WorldOptions wo;
    wo.zones_x = wo.zones_y = 1;
    wo.robots = 2;
    wo.fps = 10;
    wo.max_speed = 0.5;
    world_ = sim::MakeWorld(wo);
    sim::SaveWorldOptions((dir_ / "world.yaml").string(), wo);
    field::SaveFieldLayout((dir_ / "site/field.yaml").string(), world_.layout);
    const sim::WorldCamera& cam = world_.cameras.at(0);
    zone_name_ = cam.name;
    vision::Zone zone;
    zone.name = cam.name;
    zone.camera = cam.camera;
    zone.polygon_from_camera = cam.polygon_from_camera;
    zone.calibration_id = vision::CalibrationId(zone);
    true_zone_ = zone;
    vision::SaveZone(ZoneFile().string(), zone);
  }
  fs::path ZoneFile() const { return dir_ / "site/zones" / (zone_name_ + ".yaml"); }
  std::string Endpoint(int offset) const { return "tcp://127.0.0.1:" + std::to_string(kBase + offset); }

  pid_t Aggregator() {
    return util::Spawn({Bin("aggregator", "birdseye-aggregator"), "--site", (dir_ / "site").string(), "--listen", Endpoint(0),
                        "--publish", Endpoint(1), "--clock", Endpoint(2), "--record", "", "--seconds", "300"},
                       (dir_ / "aggregator.log").string(), util::LogMode::kAppend);
  }
  pid_t Node() {
    return util::Spawn({Bin("node", "birdseye-node"), "--aggregator", Endpoint(0), "--node-id", zone_name_, "--source",
                        "sim:" + (dir_ / "world.yaml").string() + "?zone=" + zone_name_ + "&live=1&start=" + std::to_string(start_ns_),
                        "--cache-dir", (dir_ / "cache").string(), "--publish", Endpoint(5), "--output", "", "--decimate", "2"},
                       (dir_ / "node.log").string(), util::LogMode::kAppend);
  }

  // Mean x and y offsets (m) of a frame's robot detections from the truth at its capture time,
  // and the count of detections; 0 detections when none.
  struct Offset {
    double dx = 0, dy = 0;
    int n = 0;
  };
  Offset OffsetOf(const messages::ZoneFrame& f) const {
    Offset o;
    const auto truth = sim::WorldRobotsAt(world_, (f.t_capture_ns - start_ns_) * 1e-9);
    for (const auto& d : f.detections) {
      for (const auto& r : truth) {
        if (r.name != d.robot) continue;
        o.dx += d.x - r.x;
        o.dy += d.y - r.y;
        ++o.n;
      }
    }
    if (o.n) {
      o.dx /= o.n;
      o.dy /= o.n;
    }
    return o;
  }

  static constexpr int kBase = 28655;
  fs::path dir_;
  sim::World world_;
  std::string zone_name_;
  vision::Zone true_zone_;
  int64_t start_ns_ = 0;
};

TEST_F(SiteTest, ANodeWithOnlyAggregatorAndNodeIdFollowsTheSiteFolder) {
  start_ns_ = util::WallNs() + 2'000'000'000;
  Listener listen;
  listen.ConnectAggregator(Endpoint(1));
  listen.ConnectNode(Endpoint(5));
  const pid_t aggregator = Aggregator();
  const pid_t node = Node();

  // 1. The aggregator tracks the robots from the node's output (fetched zone and field).
  auto confirmed_tracks = [&] {
    std::map<std::string, int> close;  // robot -> track messages within 5 mm of the truth
    for (const auto& w : listen.tracks) {
      const auto truth = sim::WorldRobotsAt(world_, (w.t_ns - start_ns_) * 1e-9);
      for (const auto& t : w.tracks) {
        for (const auto& r : truth) {
          if (r.name == t.robot && std::hypot(t.x - r.x, t.y - r.y) < 0.005) ++close[t.robot];
        }
      }
    }
    int robots = 0;
    for (const auto& [robot, n] : close) robots += n >= 10;
    return robots;
  };
  listen.Listen(30, [&] { return confirmed_tracks() == 2; });
  ASSERT_EQ(confirmed_tracks(), 2) << "both robots tracked within 5 mm of the truth, 10 times each; see " << dir_;
  auto latest_status = [&]() -> messages::NodeStatus { return listen.statuses.empty() ? messages::NodeStatus{} : listen.statuses.back(); };
  listen.Listen(1.5);
  const messages::NodeStatus first = latest_status();
  EXPECT_EQ(first.node_id, zone_name_);
  EXPECT_EQ(first.config_source, "site");
  EXPECT_EQ(first.config_error, "");
  EXPECT_EQ(first.site_revision.size(), 16u);
  EXPECT_EQ(first.calibration_id, true_zone_.calibration_id);
  bool applied = false;
  for (const auto& e : listen.events) applied |= e.kind == messages::EventKind::kConfigApplied && e.subject == zone_name_;
  EXPECT_TRUE(applied) << "config_applied for " << zone_name_;

  // 2. The camera moved 5 cm along x in the file: the node's output moves within 5 s.
  vision::Zone moved = true_zone_;
  moved.polygon_from_camera.translation().x() += 0.05;
  moved.calibration_id = vision::CalibrationId(moved);
  const std::string moved_text = [&] {
    vision::SaveZone((dir_ / "moved.yaml").string(), moved);
    return ReadFile(dir_ / "moved.yaml");
  }();
  const size_t before = listen.frames.size();
  const int64_t edit_ns = util::WallNs();
  std::ofstream(ZoneFile(), std::ios::binary | std::ios::trunc) << moved_text;  // in place, as an editor saves
  int64_t moved_ns = 0;
  listen.Listen(10, [&] {
    for (size_t k = before; k < listen.frames.size() && !moved_ns; ++k) {
      const Offset o = OffsetOf(listen.frames[k].second);
      if (o.n && o.dx > 0.04) moved_ns = listen.frames[k].first;
    }
    return moved_ns != 0;
  });
  ASSERT_NE(moved_ns, 0) << "the node's output never moved";
  const double latency_s = (moved_ns - edit_ns) * 1e-9;
  std::printf("edit -> moved output: %.2f s\n", latency_s);
  EXPECT_LT(latency_s, 5.0);
  listen.Listen(1.5);
  {
    int n = 0;
    double dx = 0, dy = 0;
    for (size_t k = listen.frames.size() - 10; k < listen.frames.size(); ++k) {
      const Offset o = OffsetOf(listen.frames[k].second);
      if (!o.n) continue;
      dx += o.dx;
      dy += o.dy;
      ++n;
    }
    ASSERT_GT(n, 0);
    EXPECT_NEAR(dx / n, 0.05, 0.003) << "the whole 5 cm, along x";
    EXPECT_NEAR(dy / n, 0.0, 0.003);
  }
  const messages::NodeStatus second = latest_status();
  EXPECT_NE(second.site_revision, first.site_revision);
  EXPECT_EQ(second.calibration_id, moved.calibration_id);
  EXPECT_EQ(second.config_error, "");

  // 3. A broken edit: refused by the aggregator (event naming file and field), reported by the
  // node (NodeStatus.config_error, and so config_refused for the node), the output unchanged.
  std::string broken = moved_text;
  const auto at = broken.find("rotation: [");
  ASSERT_NE(at, std::string::npos);
  broken.insert(at + std::string("rotation: [").size(), "7");  // 0.99... -> 70.99...: no rotation
  const size_t events_before = listen.events.size(), frames_before = listen.frames.size();
  std::ofstream(ZoneFile(), std::ios::binary | std::ios::trunc) << broken;
  const std::string file_rel = "zones/" + zone_name_ + ".yaml";
  auto refused = [&](const std::string& subject) -> const messages::Event* {
    for (size_t k = events_before; k < listen.events.size(); ++k) {
      if (listen.events[k].kind == messages::EventKind::kConfigRefused && listen.events[k].subject == subject) return &listen.events[k];
    }
    return nullptr;
  };
  listen.Listen(10, [&] { return refused(file_rel) && refused(zone_name_); });
  const messages::Event* by_site = refused(file_rel);
  ASSERT_TRUE(by_site) << "config_refused for " << file_rel;
  EXPECT_NE(by_site->detail.find(ZoneFile().string()), std::string::npos) << by_site->detail;
  EXPECT_NE(by_site->detail.find("polygon_from_camera.rotation"), std::string::npos) << by_site->detail;
  const messages::Event* by_node = refused(zone_name_);
  ASSERT_TRUE(by_node) << "config_refused for the node " << zone_name_;
  EXPECT_NE(by_node->detail.find("polygon_from_camera.rotation"), std::string::npos) << by_node->detail;
  listen.Listen(1.5);
  const messages::NodeStatus third = latest_status();
  EXPECT_NE(third.config_error.find(file_rel), std::string::npos) << third.config_error;
  EXPECT_NE(third.config_error.find("polygon_from_camera.rotation"), std::string::npos) << third.config_error;
  EXPECT_EQ(third.site_revision, second.site_revision) << "the last good revision stays";
  {
    int n = 0;
    for (size_t k = frames_before; k < listen.frames.size(); ++k) {
      const Offset o = OffsetOf(listen.frames[k].second);
      if (!o.n) continue;
      EXPECT_NEAR(o.dx, 0.05, 0.005) << "frame " << listen.frames[k].second.seq;
      ++n;
    }
    EXPECT_GT(n, 10) << "the node kept publishing";
  }

  // 4. Both stopped; the node restarted with the aggregator down starts from its cache (the
  // moved zone), and publishes.
  EXPECT_EQ(util::Terminate(node, std::chrono::milliseconds(5000)), 0);
  EXPECT_EQ(util::Terminate(aggregator, std::chrono::milliseconds(5000)), 0);
  const size_t frames_cached = listen.frames.size();
  const pid_t again = Node();
  int cached_frames = 0;
  listen.Listen(20, [&] {
    cached_frames = 0;
    for (size_t k = frames_cached; k < listen.frames.size(); ++k) {
      const Offset o = OffsetOf(listen.frames[k].second);
      if (o.n && std::abs(o.dx - 0.05) < 0.005) ++cached_frames;
    }
    return cached_frames >= 10;
  });
  EXPECT_GE(cached_frames, 10) << "frames mapped with the cached (moved) zone";
  EXPECT_EQ(util::Terminate(again, std::chrono::milliseconds(5000)), 0);
  EXPECT_NE(ReadFile(dir_ / "node.log").find("starting from the cached revision " + second.site_revision), std::string::npos);
}

}  // namespace
}  // namespace birdseye
