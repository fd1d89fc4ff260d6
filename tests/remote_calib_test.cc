// A zone calibrated over the network, as on the day a camera is mounted: a camera-only
// birdseye-node (--serve, no --zone/--field) on a live simulated zone, and birdseye-calib zone
// --node pooling its frames; the camera pose must come within 2 mm and 0.05 degrees of the
// simulator's truth. Also the preview such a node streams (tags outlined by its own detector).
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <thread>

#include <gtest/gtest.h>

#include "core/util/process.h"
#include "core/vision/zone.h"
#include "remote/camera_client.h"
#include "tests/shell.h"

namespace birdseye {
namespace {

namespace fs = std::filesystem;
using testing_util::Outcome;
using testing_util::Shell;

std::string Bin(const std::string& sub, const std::string& name) {
  const char* dir = std::getenv("BIRDSEYE_BUILD_DIR");
  return (fs::path(dir ? dir : "build") / sub / name).string();
}

std::string ReadText(const fs::path& path) {
  std::ifstream in(path);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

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
      EXPECT_EQ(status, 0) << "the node did not stop cleanly: " << ReadText(D("node.log"));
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
  ASSERT_EQ(calib.status, 0) << calib.output << "\nnode log:\n" << ReadText(D("node.log"));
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
  const std::string log = ReadText(D("node.log"));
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

TEST(RemoteCalibCli, ZoneWithoutFieldAndImageWithNodeAreErrorsNamingTheFlag) {
  const Outcome node = Shell(Bin("node", "birdseye-node") + " --zone z.yaml --source images:. --serve tcp://127.0.0.1:28570");
  EXPECT_EQ(node.status, 2) << node.output;
  EXPECT_NE(node.output.find("--field"), std::string::npos) << node.output;
  const Outcome calib = Shell(Bin("calib", "birdseye-calib") +
                              " zone --node tcp://127.0.0.1:28570 --image floor.png --camera c.yaml --field f.yaml --out z.yaml");
  EXPECT_EQ(calib.status, 2) << calib.output;
  EXPECT_NE(calib.output.find("--image or --node: give exactly one"), std::string::npos) << calib.output;
}

}  // namespace
}  // namespace birdseye
