// A keyed aggregator under attack, with real processes on loopback (docs/security.md):
// birdseye-aggregator --secret-key --authorized and a keyed simulated birdseye-node track the
// robots while this test, from the same machine, tries what a student on the classroom network
// could: frames that drag a robot away at 0.5 m/s and frames for a robot that is not on the
// floor (a ghost), sent with no keys, with an unknown key, with a robot's key posing as the node,
// and with another node's key posing as this node id; a belief for another robot from a robot
// key, a status and a clock ping from a viewer key; and a subscriber without keys on the publish
// port. Checked against the simulator's truth: the dragged robot's fused track stays within 3 cm
// of its true pose, no ghost track appears, the keyless subscriber receives nothing, and the
// aggregator counts each refusal under its reason and each denied handshake.
//
// The second test sends a frame stamped an hour ahead from the authorized node itself: the
// robot's track must keep following the truth (issue 12's capture-time window, another part).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <regex>
#include <sstream>
#include <thread>

#include <gtest/gtest.h>
#include <zmq.hpp>

#include "core/field/field_layout.h"
#include "core/util/clock.h"
#include "core/util/process.h"
#include "core/vision/zone.h"
#include "core/wire/wire.h"
#include "net/keys.h"
#include "net/security.h"
#include "sim/world.h"
#include "tests/shell.h"

namespace birdseye {
namespace {

namespace fs = std::filesystem;
using birdseye::testing_util::Bin;
using birdseye::testing_util::ReadFile;
using testing_util::Shell;

constexpr int kBase = 28750;  // ingest; publish +1, clock +2
std::string Endpoint(int offset) { return "tcp://127.0.0.1:" + std::to_string(kBase + offset); }

// A SUB on the aggregator's publish port (keyed or not), keeping what it hears.
class Listener {
 public:
  explicit Listener(const net::Curve& curve) : sub_(context_, zmq::socket_type::sub) {
    sub_.set(zmq::sockopt::linger, 0);
    sub_.set(zmq::sockopt::subscribe, "");
    net::Secure(&sub_, net::SocketKind::kWorld, curve);
    sub_.connect(Endpoint(1));
  }
  // Takes what arrives until `until_ns` (wall clock), calling each() between polls.
  void Until(int64_t until_ns, const std::function<void()>& each = [] {}) {
    zmq::pollitem_t item{sub_.handle(), 0, ZMQ_POLLIN, 0};
    while (util::WallNs() < until_ns) {
      zmq::poll(&item, 1, std::chrono::milliseconds(10));
      Drain();
      each();
    }
  }
  void Drain() {
    std::string why;
    for (;;) {
      zmq::message_t topic, body;
      if (!sub_.recv(topic, zmq::recv_flags::dontwait)) return;
      ++messages;
      if (!topic.more() || !sub_.recv(body, zmq::recv_flags::dontwait)) continue;
      const std::string t = topic.to_string();
      if (t == wire::kTopicTrack) {
        if (auto w = wire::DecodeWorldState(body.to_string(), &why)) tracks.push_back(*w);
      } else if (t == wire::kTopicWorld) {
        if (auto w = wire::DecodeWorldState(body.to_string(), &why)) worlds.push_back(*w);
      }
    }
  }
  uint64_t messages = 0;
  std::vector<messages::WorldState> tracks;  // birdseye/track
  std::vector<messages::WorldState> worlds;  // birdseye/world

 private:
  zmq::context_t context_;
  zmq::socket_t sub_;
};

// One attacker: a PUSH (and a DEALER for pings) to the aggregator with the given keys.
class Attacker {
 public:
  Attacker(const std::string& name, const net::Curve& curve)
      : name_(name), push_(context_, zmq::socket_type::push), dealer_(context_, zmq::socket_type::dealer) {
    for (auto* s : {&push_, &dealer_}) s->set(zmq::sockopt::linger, 0);
    net::Secure(&push_, net::SocketKind::kIngest, curve);
    net::Secure(&dealer_, net::SocketKind::kClock, curve);
    push_.connect(Endpoint(0));
    dealer_.connect(Endpoint(2));
  }
  void Send(const std::string& topic, const std::string& body) {
    (void)push_.send(zmq::buffer(topic), zmq::send_flags::sndmore | zmq::send_flags::dontwait);
    (void)push_.send(zmq::buffer(body), zmq::send_flags::dontwait);
  }
  void Ping(const std::string& node_id) {
    (void)dealer_.send(zmq::buffer(wire::Encode(wire::Ping{node_id, 1, util::WallNs(), 0, 0})), zmq::send_flags::dontwait);
  }
  const std::string& name() const { return name_; }

 private:
  std::string name_;
  zmq::context_t context_;
  zmq::socket_t push_, dealer_;
};

class Security : public testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::path(testing::TempDir()) / "birdseye_security_test";
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    sim::WorldOptions wo;
    wo.zones_x = wo.zones_y = 1;
    wo.robots = 2;
    wo.fps = 10;
    wo.max_speed = 0.5;
    world_ = sim::MakeWorld(wo);
    sim::SaveWorldOptions((dir_ / "world.yaml").string(), wo);
    // A robot in the field file that is not on the floor: the ghost the attackers try to raise.
    field::FieldLayout layout = world_.layout;
    ASSERT_GE(layout.robots.size(), 2u);
    field::Robot ghost = layout.robots[0];
    ghost.name = "ghost";
    ghost.tag = 0;
    for (const auto& r : layout.robots) ghost.tag = std::max(ghost.tag, r.tag + 1);
    for (const auto& t : layout.floor_tags) ghost.tag = std::max(ghost.tag, t.id + 1);
    for (const auto& t : layout.landmarks) ghost.tag = std::max(ghost.tag, t.id + 1);
    ghost_tag_ = ghost.tag;
    layout.robots.push_back(ghost);
    field::SaveFieldLayout((dir_ / "field.yaml").string(), layout);
    const sim::WorldCamera& cam = world_.cameras.at(0);
    node_id_ = cam.name;
    vision::Zone zone;
    zone.name = cam.name;
    zone.camera = cam.camera;
    zone.polygon_from_camera = cam.polygon_from_camera;
    zone.calibration_id = vision::CalibrationId(zone);
    vision::SaveZone((dir_ / "zone.yaml").string(), zone);
    victim_ = world_.layout.robots[0].name;
    other_ = world_.layout.robots[1].name;

    // The site's keys, made as a user makes them; the authorized folder as docs/security.md says.
    const fs::path keys = dir_ / "keys", auth = dir_ / "authorized";
    const auto made = Shell(Bin("net", "birdseye-keys") + " generate --out " + keys.string() + " aggregator " + node_id_ +
                            " zone9 " + victim_ + " viewer1 stranger");
    ASSERT_EQ(made.status, 0) << made.output;
    for (const auto& [role, name] : std::vector<std::pair<std::string, std::string>>{
             {"nodes", node_id_}, {"nodes", "zone9"}, {"robots", victim_}, {"viewers", "viewer1"}}) {
      fs::create_directories(auth / role);
      fs::copy_file(keys / (name + ".public"), auth / role / (name + ".public"));
    }
  }
  net::Curve Client(const std::string& name) const {
    net::ClientKeyFiles f;
    f.secret_key = (dir_ / "keys" / (name + ".secret")).string();
    f.server_key = (dir_ / "keys" / "aggregator.public").string();
    return f.Load();
  }
  // The keyed aggregator and the keyed node (live simulated frames from start_ns_).
  void Start() {
    start_ns_ = util::WallNs() + 1'500'000'000;
    aggregator_ = util::Spawn({Bin("aggregator", "birdseye-aggregator"), "--field", (dir_ / "field.yaml").string(), "--listen",
                               Endpoint(0), "--publish", Endpoint(1), "--clock", Endpoint(2), "--record", "", "--seconds", "120",
                               "--secret-key", (dir_ / "keys/aggregator.secret").string(), "--authorized",
                               (dir_ / "authorized").string()},
                              (dir_ / "aggregator.log").string());
    node_ = util::Spawn({Bin("node", "birdseye-node"), "--zone", (dir_ / "zone.yaml").string(), "--field",
                         (dir_ / "field.yaml").string(), "--aggregator", Endpoint(0), "--source",
                         "sim:" + (dir_ / "world.yaml").string() + "?zone=" + node_id_ + "&live=1&start=" + std::to_string(start_ns_),
                         "--output", "", "--decimate", "2", "--secret-key", (dir_ / "keys" / (node_id_ + ".secret")).string(),
                         "--aggregator-key", (dir_ / "keys/aggregator.public").string()},
                        (dir_ / "node.log").string());
  }
  // Stops both; the aggregator's log (its last line counts denials and refusals).
  std::string Stop() {
    EXPECT_EQ(util::Terminate(node_, std::chrono::milliseconds(5000)), 0) << ReadFile(dir_ / "node.log");
    EXPECT_EQ(util::Terminate(aggregator_, std::chrono::milliseconds(5000)), 0);
    return ReadFile(dir_ / "aggregator.log");
  }
  // The count the aggregator's stop line gives for key ("denied" for handshakes), -1 if none.
  static int64_t Counted(const std::string& log, const std::string& key) {
    std::smatch m;
    if (key == "denied") {
      if (std::regex_search(log, m, std::regex("authentication: ([0-9]+) handshakes denied"))) return std::stoll(m[1]);
      return -1;
    }
    const auto line = log.find("authentication: ");
    if (line == std::string::npos) return -1;
    const std::string rest = log.substr(line, log.find('\n', line) - line);
    if (std::regex_search(rest, m, std::regex(" " + key + "=([0-9]+)"))) return std::stoll(m[1]);
    return -1;
  }
  // The victim's true pose at an aggregator time (ns).
  sim::RobotState Truth(const std::string& robot, int64_t t_ns) const {
    for (const auto& r : sim::WorldRobotsAt(world_, (t_ns - start_ns_) * 1e-9)) {
      if (r.name == robot) return r;
    }
    ADD_FAILURE() << "no robot " << robot;
    return {};
  }
  // A forged frame as node_id: the victim dragged away at 0.5 m/s since drag_start_ns, and the
  // ghost in the middle of the floor, stamped t_ns.
  std::string Forged(const std::string& node_id, int64_t t_ns, int64_t drag_start_ns, uint64_t seq) const {
    messages::ZoneFrame f;
    f.node_id = node_id;
    f.seq = seq;
    f.t_capture_ns = f.t_sent_ns = t_ns;
    const sim::RobotState truth = Truth(victim_, t_ns);
    messages::Detection d;
    d.tag = world_.layout.robots[0].tag;
    d.robot = victim_;
    d.x = truth.x + 0.5 * (t_ns - drag_start_ns) * 1e-9;
    d.y = truth.y;
    d.yaw = truth.yaw;
    d.cov_xy = Eigen::Matrix2d::Identity() * 1e-6;
    d.yaw_var = 1e-4;
    messages::Detection g = d;
    g.tag = ghost_tag_;
    g.robot = "ghost";
    g.x = truth.x + 0.3;
    f.detections = {d, g};
    return wire::Encode(f);
  }
  // The worst distance (m) of the robot's fused tracks from its truth over track messages at
  // or after from_ns, and how many there were.
  std::pair<double, int> WorstError(const Listener& l, const std::string& robot, int64_t from_ns) const {
    double worst = 0;
    int n = 0;
    for (const auto& w : l.tracks) {
      if (w.t_ns < from_ns) continue;
      for (const auto& t : w.tracks) {
        if (t.robot != robot) continue;
        const auto r = Truth(robot, w.t_ns);
        worst = std::max(worst, std::hypot(t.x - r.x, t.y - r.y));
        ++n;
      }
    }
    return {worst, n};
  }

  fs::path dir_;
  sim::World world_;
  std::string node_id_, victim_, other_;
  int ghost_tag_ = 0;
  int64_t start_ns_ = 0;
  pid_t aggregator_ = -1, node_ = -1;
};

TEST_F(Security, AttacksWithoutTheRightKeyAreRefusedAndCounted) {
  Listener keyed(Client("viewer1")), keyless(net::Curve{});
  Start();
  // The real robot is tracked before the attacks begin.
  keyed.Until(start_ns_ + 4'000'000'000);
  const auto before = WorstError(keyed, victim_, start_ns_ + 2'000'000'000);
  ASSERT_GT(before.second, 10) << "the keyed node's frames reach the keyed aggregator; see " << dir_;
  EXPECT_LT(before.first, 0.01);

  // Five seconds of attacks at 10 Hz each.
  Attacker plain("no keys", net::Curve{}), stranger("an unknown key", Client("stranger"));
  Attacker robot("a robot key posing as the node", Client(victim_)), other_node("zone9's key posing as the node", Client("zone9"));
  Attacker viewer("a viewer key", Client("viewer1"));
  const int64_t attack_ns = util::WallNs(), attack_end = attack_ns + 5'000'000'000;
  int64_t next_ns = attack_ns;
  uint64_t seq = 1'000'000;
  keyed.Until(attack_end, [&] {
    const int64_t now = util::WallNs();
    if (now < next_ns) return;
    next_ns += 100'000'000;
    for (Attacker* a : {&plain, &stranger, &robot, &other_node}) a->Send(wire::kTopicFrame, Forged(node_id_, now, attack_ns, ++seq));
    messages::Belief b;
    b.robot = other_;
    b.has_pose = true;
    robot.Send(wire::kTopicBelief, wire::Encode(b));  // robot key: a belief for another robot
    messages::NodeStatus s;
    s.node_id = node_id_;
    s.clock_offset_ns = -10'000'000'000;  // the forged offset that un-confirmed robots
    viewer.Send(wire::kTopicStatus, wire::Encode(s));  // viewer key: sends nothing
    other_node.Send(wire::kTopicStatus, wire::Encode(s));
    viewer.Ping(node_id_);
  });
  keyed.Until(util::WallNs() + 1'000'000'000);
  const auto during = WorstError(keyed, victim_, attack_ns);
  std::printf("victim's track during the attacks: %d track messages, worst %.1f mm from the truth\n", during.second,
              during.first * 1e3);
  EXPECT_GT(during.second, 30) << "the real robot stays tracked";
  EXPECT_LT(during.first, 0.03) << "the forged frames did not drag the track";
  for (const auto& w : keyed.worlds) {
    for (const auto& t : w.tracks) EXPECT_NE(t.robot, "ghost") << "a ghost track appeared";
  }
  EXPECT_GT(keyed.worlds.size(), 100u) << "the keyed viewer hears the world states";
  keyless.Drain();
  EXPECT_EQ(keyless.messages, 0u) << "a subscriber without keys hears nothing";

  const std::string log = Stop();
  std::printf("%s\n", log.substr(log.find("authentication: ")).c_str());
  EXPECT_GE(Counted(log, "denied"), 1) << "the unknown key's handshake; " << log;
  EXPECT_GE(Counted(log, "role"), 50) << "robot-key frames, viewer-key statuses and pings; " << log;
  EXPECT_GE(Counted(log, "identity_mismatch"), 50) << "zone9's frames and statuses, the robot's belief for another robot; " << log;
  EXPECT_NE(log.find("denied a CURVE handshake"), std::string::npos) << log;
  EXPECT_NE(log.find("refused a message from "), std::string::npos) << "logged with the sender's identity; " << log;
}

TEST_F(Security, AFutureStampedFrameFromTheNodeDoesNotFreezeTheTrack) {
  Listener keyed(Client("viewer1"));
  Start();
  keyed.Until(start_ns_ + 4'000'000'000);
  ASSERT_GT(WorstError(keyed, victim_, start_ns_ + 2'000'000'000).second, 10) << "tracked before; see " << dir_;
  // The node's own key (stolen, or a node with its clock an hour ahead): one frame at +1 h.
  Attacker node(node_id_ + "'s own key", Client(node_id_));
  std::this_thread::sleep_for(std::chrono::milliseconds(300));  // the handshake
  const int64_t sent_ns = util::WallNs();
  node.Send(wire::kTopicFrame, Forged(node_id_, sent_ns + 3600'000'000'000, sent_ns + 3600'000'000'000, 1));
  keyed.Until(sent_ns + 3'000'000'000);
  const auto after = WorstError(keyed, victim_, sent_ns + 500'000'000);
  std::printf("after the future frame: %d track messages, worst %.1f mm\n", after.second, after.first * 1e3);
  EXPECT_GT(after.second, 15) << "the track keeps being updated by the real frames";
  EXPECT_LT(after.first, 0.03);
  const std::string log = Stop();
  EXPECT_GE(Counted(log, "capture_time"), 1) << log;
}

}  // namespace
}  // namespace birdseye
