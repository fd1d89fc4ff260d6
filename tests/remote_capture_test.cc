// Intrinsics captured over the network, as a person does it with a board under a mounted camera:
// a camera-only birdseye-node (--serve) whose camera is a GStreamer loop of rendered frames of a
// chessboard walked under the simulator's camera (each pose reached in motion, then held), and
// birdseye-calib capture --node keeping the held, new views; birdseye-calib intrinsics on them
// must give the simulator's fx, fy, cx, cy. Then Ctrl-C in a capture: it stops, keeps whole
// views and exits 0.
#include <signal.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <thread>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "core/geometry/camera_io.h"
#include "core/util/process.h"
#include "sim/renderer.h"
#include "sim/scene.h"
#include "tests/shell.h"

namespace birdseye {
namespace {

namespace fs = std::filesystem;
using birdseye::testing_util::Bin;
using birdseye::testing_util::ReadFile;
using testing_util::Outcome;
using testing_util::Shell;

constexpr int kPort = 28590;  // the node's --serve port (the preview takes 28591)
constexpr double kFps = 8;    // the GStreamer loop's frame rate, Hz
const char* const kBoardFlags = " --board chessboard --cols 9 --rows 6 --square 0.04";

// The "cells N/M" counts of every coverage line in a capture's output, in order.
std::vector<std::pair<int, int>> CellCounts(const std::string& output) {
  std::vector<std::pair<int, int>> out;
  const std::regex cells(R"(cells (\d+)/(\d+))");
  for (auto it = std::sregex_iterator(output.begin(), output.end(), cells); it != std::sregex_iterator(); ++it) {
    out.emplace_back(std::stoi((*it)[1]), std::stoi((*it)[2]));
  }
  return out;
}

class RemoteCapture : public testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = fs::path(testing::TempDir()) / "birdseye_remote_capture";
    fs::remove_all(dir_);
    fs::create_directories(dir_ / "frames");
    // The simulator's camera (640x480, 70 degrees, its lens distortion) and a 9x6 chessboard of
    // 40 mm squares at 20 poses over the image, tilted up to 40 degrees.
    sim::ZoneSceneOptions o;
    o.width = 640;
    o.height = 480;
    o.render.supersample = 2;
    o.render.noise_sigma = 1.0;
    o.render.blur_sigma_px = 0.5;
    truth_ = sim::MakeZoneScene(o).camera;
    const sim::RayMap rays(truth_);
    const sim::BoardSpec board;  // chessboard 9 x 6, 0.04 m
    const auto poses = sim::BoardPoses(truth_, board, 20, 5);
    int frame = 0;
    auto write = [&](const cv::Mat& gray) {
      char name[32];
      std::snprintf(name, sizeof(name), "f_%03d.png", frame++);
      ASSERT_TRUE(cv::imwrite((dir_ / "frames" / name).string(), gray));
    };
    for (size_t i = 0; i < poses.size(); ++i) {
      const geometry::Isometry3& from = poses[i == 0 ? poses.size() - 1 : i - 1];
      geometry::Isometry3 between = geometry::Isometry3::Identity();
      between.linear() = Eigen::Quaterniond(from.linear()).slerp(0.5, Eigen::Quaterniond(poses[i].linear())).toRotationMatrix();
      between.translation() = 0.5 * (from.translation() + poses[i].translation());
      write(sim::RenderBoardView(rays, between, board, o.render, frame));  // in motion
      for (int k = 0; k < 4; ++k) write(sim::RenderBoardView(rays, poses[i], board, o.render, frame));  // held
    }
    frames_ = frame;
    const std::string source = "gst:multifilesrc location=" + (dir_ / "frames" / "f_%03d.png").string() +
                               " loop=true caps=image/png,framerate=" + std::to_string(static_cast<int>(kFps)) +
                               "/1 ! pngdec";
    node_ = util::Spawn({Bin("node", "birdseye-node"), "--source", source, "--serve", Endpoint(), "--node-id", "zone3",
                         "--output", ""},
                        (dir_ / "node.log").string());
  }
  static void TearDownTestSuite() {
    if (node_ > 0) {
      const int status = util::Terminate(node_, std::chrono::milliseconds(5000));
      EXPECT_EQ(status, 0) << "the node did not stop cleanly: " << ReadFile(dir_ / "node.log");
    }
  }
  static std::string Endpoint() { return "tcp://127.0.0.1:" + std::to_string(kPort); }
  static fs::path dir_;
  static geometry::CameraModel truth_;
  static int frames_;
  static pid_t node_;
};
fs::path RemoteCapture::dir_;
geometry::CameraModel RemoteCapture::truth_;
int RemoteCapture::frames_ = 0;
pid_t RemoteCapture::node_ = -1;

TEST_F(RemoteCapture, HeldViewsFillTheGridAndCalibrateTheCamera) {
  const std::string views = (dir_ / "views").string();
  // timeout: a capture that never reaches --count would wait for views for ever.
  const Outcome capture = Shell("timeout 60 " + Bin("calib", "birdseye-calib") + " capture --node " + Endpoint() + kBoardFlags + " --out " +
                                views + " --count 12 --timeout 20");
  ASSERT_EQ(capture.status, 0) << capture.output << "\nnode log:\n" << ReadFile(dir_ / "node.log");
  // One coverage grid per kept view (stdout is no terminal), then the final one; cells only fill.
  const auto cells = CellCounts(capture.output);
  ASSERT_GE(cells.size(), 12u) << capture.output;
  for (size_t i = 1; i < cells.size(); ++i) EXPECT_GE(cells[i].first, cells[i - 1].first) << capture.output;
  EXPECT_LT(cells.front().first, cells.back().first) << "the grid fills as views are kept";
  EXPECT_GE(cells.back().first, cells.back().second * 6 / 10) << capture.output;
  EXPECT_NE(capture.output.find("views 12/12"), std::string::npos) << capture.output;
  EXPECT_NE(capture.output.find("next: birdseye-calib intrinsics --images " + views), std::string::npos) << capture.output;
  size_t kept = 0;
  for (const auto& e : fs::directory_iterator(views)) kept += e.path().extension() == ".png";
  EXPECT_EQ(kept, 12u);
  if (const size_t at = capture.output.rfind("views 12/12"); at != std::string::npos) {
    std::printf("capture: %s", capture.output.substr(at).c_str());
  }

  const Outcome intr = Shell(Bin("calib", "birdseye-calib") + " intrinsics --images " + views + kBoardFlags + " --out " +
                             (dir_ / "camera.yaml").string());
  ASSERT_EQ(intr.status, 0) << intr.output;
  const geometry::CameraModel got = geometry::LoadCamera((dir_ / "camera.yaml").string());
  std::printf("intrinsics from %zu views: fx %.2f (true %.2f) fy %.2f (%.2f) cx %.2f (%.2f) cy %.2f (%.2f)\n", kept, got.fx,
              truth_.fx, got.fy, truth_.fy, got.cx, truth_.cx, got.cy, truth_.cy);
  EXPECT_NEAR(got.fx / truth_.fx, 1, 0.005);
  EXPECT_NEAR(got.fy / truth_.fy, 1, 0.005);
  EXPECT_NEAR(got.cx, truth_.cx, 2.0);
  EXPECT_NEAR(got.cy, truth_.cy, 2.0);
}

TEST_F(RemoteCapture, CtrlCStopsKeepingWholeViewsAndExitsZero) {
  const fs::path views = dir_ / "views_interrupted";
  const fs::path log = dir_ / "capture_interrupted.log";
  // --count 40 is more views than the loop holds, so only Ctrl-C ends it.
  const pid_t capture = util::Spawn({Bin("calib", "birdseye-calib"), "capture", "--node", Endpoint(), "--board", "chessboard",
                                     "--cols", "9", "--rows", "6", "--square", "0.04", "--out", views.string(), "--count",
                                     "40", "--timeout", "20"},
                                    log.string());
  auto kept = [&] {
    int n = 0;
    std::error_code ec;
    for (const auto& e : fs::directory_iterator(views, ec)) n += e.path().extension() == ".png";
    return n;
  };
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(30);
  while (kept() < 4 && std::chrono::steady_clock::now() < deadline) std::this_thread::sleep_for(std::chrono::milliseconds(20));
  ASSERT_GE(kept(), 4) << ReadFile(log);
  ASSERT_EQ(::kill(capture, SIGINT), 0);
  const auto status = util::WaitFor(capture, std::chrono::milliseconds(20000));
  if (!status) util::Terminate(capture, std::chrono::milliseconds(100));
  ASSERT_TRUE(status) << "capture did not stop on SIGINT:\n" << ReadFile(log);
  const std::string output = ReadFile(log);
  EXPECT_EQ(*status, 0) << output;
  EXPECT_NE(output.find("interrupted: stopped by Ctrl-C"), std::string::npos) << output;
  const int n = kept();
  EXPECT_NE(output.find(std::to_string(n) + " views in " + views.string()), std::string::npos) << output;
  const auto cells = CellCounts(output);
  ASSERT_FALSE(cells.empty()) << output;
  EXPECT_NE(output.find("views " + std::to_string(n) + "/40, cells " + std::to_string(cells.back().first)), std::string::npos)
      << "the final coverage is printed: " << output;
  for (const auto& e : fs::directory_iterator(views)) {
    EXPECT_EQ(e.path().extension(), ".png") << "left behind: " << e.path();
    EXPECT_FALSE(cv::imread(e.path().string(), cv::IMREAD_GRAYSCALE).empty()) << e.path() << " is not a whole PNG";
  }
}

}  // namespace
}  // namespace birdseye
