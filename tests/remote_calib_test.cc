// A zone calibrated over the network, as on the day a camera is mounted: a camera-only
// birdseye-node (--serve, no --zone/--field) on a live simulated zone, and birdseye-calib zone
// --node pooling its frames; the camera pose must come within 2 mm and 0.05 degrees of the
// simulator's truth. Also the preview such a node streams (tags outlined by its own detector),
// and the floor surveyed over the network: birdseye-calib survey --node from two camera-only
// nodes on a simulated two-camera world.
#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "core/field/field_layout.h"
#include "core/util/process.h"
#include "core/vision/zone.h"
#include "remote/camera_client.h"
#include "sim/world.h"
#include "tests/shell.h"

namespace birdseye {
namespace {

namespace fs = std::filesystem;
using birdseye::testing_util::Bin;
using birdseye::testing_util::ReadFile;
using testing_util::Outcome;
using testing_util::Shell;

constexpr int kPort = 28560;  // the node's --serve port (the preview takes 28561)

class RemoteCalib : public testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = fs::path(testing::TempDir()) / "birdseye_remote_calib";
    fs::remove_all(dir_);
    const Outcome sim = Shell(Bin("sim", "birdseye-sim") + " zone --out " + dir_.string() +
                              " --frames 0 --views 0 --fps 10 --noise 1 --blur 0.5 --supersample 3 --seed 5");
    ASSERT_EQ(sim.status, 0) << sim.output;
    node_ = util::Spawn({Bin("node", "birdseye-node"), "--source", "sim:" + D("scene.yaml") + "?frames=-1&live=1", "--serve",
                         endpoint(), "--node-id", "zone3", "--output", ""},
                        D("node.log"));
  }
  static void TearDownTestSuite() {
    if (node_ > 0) {
      const int status = util::Terminate(node_, std::chrono::milliseconds(5000));
      EXPECT_EQ(status, 0) << "the node did not stop cleanly: " << ReadFile(D("node.log"));
    }
  }
  static std::string D(const std::string& p) { return (dir_ / p).string(); }
  static std::string endpoint() { return "tcp://127.0.0.1:" + std::to_string(kPort); }
  static fs::path dir_;
  static pid_t node_;
};
fs::path RemoteCalib::dir_;
pid_t RemoteCalib::node_ = -1;

TEST_F(RemoteCalib, ZoneOverTheNetworkWithinTwoMillimetresOfTheTruth) {
  const Outcome calib = Shell(Bin("calib", "birdseye-calib") + " zone --node " + endpoint() + " --camera " +
                              D("truth/camera.yaml") + " --field " + D("field.yaml") + " --out " + D("zone.yaml") +
                              " --frames 10 --timeout 30 --name zone3");
  ASSERT_EQ(calib.status, 0) << calib.output << "\nnode log:\n" << ReadFile(D("node.log"));
  EXPECT_NE(calib.output.find("[10/10] zone3 frame "), std::string::npos) << calib.output;
  EXPECT_NE(calib.output.find("pooled 10 frames"), std::string::npos) << calib.output;
  EXPECT_NE(calib.output.find("surveyed tags never seen: "), std::string::npos) << calib.output;
  const vision::Zone zone = vision::LoadZone(D("zone.yaml"));
  const vision::Zone truth = vision::LoadZone(D("truth/zone.yaml"));
  const double centre_mm = (zone.polygon_from_camera.translation() - truth.polygon_from_camera.translation()).norm() * 1e3;
  const double rotation_deg =
      Eigen::AngleAxisd(zone.polygon_from_camera.linear().transpose() * truth.polygon_from_camera.linear()).angle() * 180 / M_PI;
  std::printf("camera centre %.3f mm and rotation %.4f deg from the truth\n", centre_mm, rotation_deg);
  EXPECT_LT(centre_mm, 2.0);
  EXPECT_LT(rotation_deg, 0.05);
  EXPECT_EQ(zone.name, "zone3");
  EXPECT_GE(zone.tags_used.size(), 10u) << "of the 12 floor tags (a robot may stand on one)";
  const std::string log = ReadFile(D("node.log"));
  EXPECT_NE(log.find("camera-only"), std::string::npos) << log;
}

TEST_F(RemoteCalib, ACameraOnlyNodeStreamsAPreviewWithItsTagsAndHasNoZone) {
  remote::PreviewSubscriber sub(endpoint());
  std::string why;
  std::optional<remote::PreviewFrame> p;
  for (int i = 0; i < 100 && !p; ++i) p = sub.Next(100, &why);
  ASSERT_TRUE(p) << why;
  EXPECT_EQ(p->preview.node_id, "zone3");
  EXPECT_EQ(p->preview.image_width, 1280u);
  EXPECT_EQ(p->image.cols, 640);
  EXPECT_EQ(p->image.rows, 360);
  int floor_tags = 0;
  for (const auto& t : p->preview.tags) floor_tags += t.tag < 12;
  EXPECT_GE(floor_tags, 10) << "the node's own detector outlines the floor tags";
  remote::CameraClient client({endpoint(), 10});
  EXPECT_FALSE(client.Zone(&why));
  EXPECT_NE(why.find("camera-only"), std::string::npos) << why;
}

constexpr int kSurveyPort = 28580;  // the survey nodes' --serve ports: 28580 and 28582 (previews + 1)

// Two camera-only nodes on a world of two cameras, one above the other (zones_y = 2): six floor
// tags under each, two more in the strip both see. The field a person starts from has only two
// tags surveyed, one under each camera; the zone files hold the true intrinsics and a pose 3 cm
// off (the survey only compares it).
class RemoteSurvey : public testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = fs::path(testing::TempDir()) / "birdseye_remote_survey";
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    sim::WorldOptions wo;
    wo.zones_x = 1;
    wo.zones_y = 2;
    wo.robots = 1;
    wo.fps = 5;
    world_ = sim::MakeWorld(wo);
    sim::SaveWorldOptions(D("world.yaml"), wo);
    field::FieldLayout by_hand = world_.layout;
    for (auto& t : by_hand.floor_tags) {
      if (t.id != 0 && t.id != 11) t = {t.id, t.size, 0, 0, 0, false};
    }
    field::SaveFieldLayout(D("field.yaml"), by_hand);
    for (size_t c = 0; c < world_.cameras.size(); ++c) {
      const auto& cam = world_.cameras[c];
      vision::Zone z;
      z.name = cam.name;
      z.camera = cam.camera;
      z.polygon_from_camera = cam.polygon_from_camera;
      z.polygon_from_camera.translation() += Eigen::Vector3d(0.03, 0, 0);
      z.calibration_id = vision::CalibrationId(z);
      vision::SaveZone(D(cam.name + ".yaml"), z);
      nodes_.push_back(util::Spawn({Bin("node", "birdseye-node"), "--source",
                                    "sim:" + D("world.yaml") + "?zone=" + cam.name + "&frames=-1&live=1", "--serve",
                                    Endpoint(c), "--node-id", cam.name, "--output", ""},
                                   D(cam.name + ".log")));
    }
  }
  static void TearDownTestSuite() {
    for (size_t c = 0; c < nodes_.size(); ++c) {
      const int status = util::Terminate(nodes_[c], std::chrono::milliseconds(5000));
      EXPECT_EQ(status, 0) << "node " << c << " did not stop cleanly: " << ReadFile(D(world_.cameras[c].name + ".log"));
    }
    nodes_.clear();
  }
  static std::string D(const std::string& p) { return (dir_ / p).string(); }
  static std::string Endpoint(size_t c) { return "tcp://127.0.0.1:" + std::to_string(kSurveyPort + 2 * c); }
  static fs::path dir_;
  static sim::World world_;
  static std::vector<pid_t> nodes_;
};
fs::path RemoteSurvey::dir_;
sim::World RemoteSurvey::world_;
std::vector<pid_t> RemoteSurvey::nodes_;

TEST_F(RemoteSurvey, TwoAnchorsPutEveryFloorTagWithinTwoMillimetres) {
  const Outcome survey = Shell(Bin("calib", "birdseye-calib") + " survey --field " + D("field.yaml") + " --zones " +
                               D("zone1.yaml") + "," + D("zone2.yaml") + " --node " + Endpoint(0) + "," + Endpoint(1) +
                               " --frames 3 --timeout 30 --anchors 0,11 --out " + D("surveyed.yaml"));
  ASSERT_EQ(survey.status, 0) << survey.output << "\nnode log:\n" << ReadFile(D("zone1.log"));
  EXPECT_NE(survey.output.find("[3/3] zone1 (zone1) frame "), std::string::npos) << survey.output;
  EXPECT_NE(survey.output.find("[3/3] zone2 (zone2) frame "), std::string::npos) << survey.output;
  EXPECT_NE(survey.output.find("zone2: 3 frames"), std::string::npos) << survey.output;
  const field::FieldLayout got = field::LoadFieldLayout(D("surveyed.yaml"));
  ASSERT_EQ(got.floor_tags.size(), world_.layout.floor_tags.size());
  EXPECT_EQ(got.floor_tags.size(), 14u) << "six under each camera and two both see";
  double max_mm = 0;
  for (size_t t = 0; t < got.floor_tags.size(); ++t) {
    const auto& truth = world_.layout.floor_tags[t];
    ASSERT_EQ(got.floor_tags[t].id, truth.id);
    EXPECT_TRUE(got.floor_tags[t].surveyed) << "tag " << truth.id;
    const double mm = 1e3 * (got.floor_tags[t].PolygonFromTag().translation() - truth.PolygonFromTag().translation()).norm();
    EXPECT_LT(mm, 2.0) << "tag " << truth.id;
    max_mm = std::max(max_mm, mm);
  }
  std::printf("surveyed over the network: every floor tag within %.3f mm of the truth\n", max_mm);
  EXPECT_EQ(survey.output.find("FLAGGED"), std::string::npos) << survey.output;
  EXPECT_EQ(survey.output.find("not connected"), std::string::npos) << survey.output;
}

TEST(RemoteCalibCli, ZoneWithoutFieldAndImageWithNodeAreErrorsNamingTheFlag) {
  const Outcome node = Shell(Bin("node", "birdseye-node") + " --zone z.yaml --source images:. --serve tcp://127.0.0.1:28570");
  EXPECT_EQ(node.status, 2) << node.output;
  EXPECT_NE(node.output.find("--field"), std::string::npos) << node.output;
  const Outcome calib = Shell(Bin("calib", "birdseye-calib") +
                              " zone --node tcp://127.0.0.1:28570 --image floor.png --camera c.yaml --field f.yaml --out z.yaml");
  EXPECT_EQ(calib.status, 2) << calib.output;
  EXPECT_NE(calib.output.find("--image or --node: give exactly one"), std::string::npos) << calib.output;
  const Outcome survey = Shell(Bin("calib", "birdseye-calib") +
                               " survey --field f.yaml --zones z1.yaml,z2.yaml --node tcp://127.0.0.1:28570 --images a.png,b.png --out s.yaml");
  EXPECT_EQ(survey.status, 2) << survey.output;
  EXPECT_NE(survey.output.find("--images or --node: give exactly one"), std::string::npos) << survey.output;
}

}  // namespace
}  // namespace birdseye
