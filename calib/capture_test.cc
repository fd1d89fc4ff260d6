#include "calib/capture.h"
#include "calib/commands.h"

#include <filesystem>
#include <map>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "core/util/config_error.h"
#include "sim/scene.h"

namespace birdseye::calib {
namespace {

namespace fs = std::filesystem;

std::string TempDir(const std::string& name) {
  const fs::path p = fs::temp_directory_path() / ("birdseye_capture_test_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(p);
  return p.string();
}

// A person walking a board under the simulator's camera: each pose is reached through a frame
// in motion (half way from the previous pose) and then held for `hold` frames, each with its own
// noise. The grabber hands them out in order, as the node's camera service would.
struct WalkedBoard {
  sim::ZoneScene scene;
  sim::BoardSpec board;
  std::vector<geometry::Isometry3> poses;
  std::vector<cv::Mat> frames;
  std::vector<int> pose_of;  // per frame: the pose held, -1 in motion

  explicit WalkedBoard(int n, int hold = 3) {
    sim::ZoneSceneOptions o;
    o.width = 640;
    o.height = 480;
    o.render.supersample = 2;
    o.render.noise_sigma = 1.0;
    o.render.blur_sigma_px = 0.5;
    scene = sim::MakeZoneScene(o);
    const sim::RayMap rays(scene.camera);
    poses = sim::BoardPoses(scene.camera, board, n, 5);
    for (int i = 0; i < static_cast<int>(poses.size()); ++i) {
      if (i > 0) {
        geometry::Isometry3 between = geometry::Isometry3::Identity();
        between.linear() = Eigen::Quaterniond(poses[i - 1].linear()).slerp(0.5, Eigen::Quaterniond(poses[i].linear())).toRotationMatrix();
        between.translation() = 0.5 * (poses[i - 1].translation() + poses[i].translation());
        frames.push_back(sim::RenderBoardView(rays, between, board, o.render, frames.size()));
        pose_of.push_back(-1);
      }
      for (int k = 0; k < hold; ++k) {
        frames.push_back(sim::RenderBoardView(rays, poses[i], board, o.render, frames.size()));
        pose_of.push_back(i);
      }
    }
  }

  FrameGrabber Grabber() const {
    return [this](uint64_t after_seq, std::string* why) -> std::optional<GrabbedFrame> {
      if (after_seq >= frames.size()) {
        *why = "no frame within 5 s (node silent)";
        return std::nullopt;
      }
      return GrabbedFrame{frames[after_seq], after_seq + 1};  // seq k is frames[k - 1]
    };
  }
};

CaptureOptions Options(const std::string& out, int count) {
  CaptureOptions o;
  o.node = "tcp://127.0.0.1:5560";
  o.out = out;
  o.select.count = count;
  return o;
}

// Only views of a held board are kept, every held pose that adds coverage is kept once, and
// `intrinsics` on the kept views recovers the simulator's camera.
TEST(CaptureViews, KeepsHeldNewViewsThatCalibrateTheCamera) {
  const WalkedBoard walk(16);
  const std::string out = TempDir("calibrate");
  const CaptureOptions o = Options(out, 14);
  std::string why;
  ASSERT_TRUE(o.Check(&why)) << why;
  std::FILE* sink = std::tmpfile();
  const CaptureResult r = CaptureViews(o, walk.Grabber(), sink, false);
  std::fclose(sink);
  EXPECT_TRUE(r.done);
  ASSERT_GE(r.files.size(), 10u);
  std::map<int, int> kept_per_pose;
  for (uint64_t seq : r.seqs) {
    const int pose = walk.pose_of[seq - 1];
    EXPECT_GE(pose, 0) << "frame " << seq << " was in motion";
    EXPECT_EQ(pose, walk.pose_of[seq - 2]) << "frame " << seq << " kept without a still frame before it";
    ++kept_per_pose[pose];
  }
  for (const auto& [pose, n] : kept_per_pose) EXPECT_EQ(n, 1) << "pose " << pose << " kept twice";
  std::vector<ViewCorners> views;
  cv::Size size;
  for (const auto& f : r.files) {
    const cv::Mat gray = cv::imread(f, cv::IMREAD_GRAYSCALE);
    size = gray.size();
    auto v = DetectBoard(gray, BoardFromFlags(o.board, o.dictionary, o.board_geometry), &why);
    ASSERT_TRUE(v) << f << ": " << why;
    views.push_back(*v);
  }
  const auto cam = CalibrateIntrinsics(views, size, geometry::LensModel::kPinhole, &why);
  ASSERT_TRUE(cam) << why;
  std::printf("kept %zu of %d frames; fx %.3f (true %.3f), fy %.3f (true %.3f), RMS %.3f px\n", r.files.size(), r.frames,
              cam->camera.fx, walk.scene.camera.fx, cam->camera.fy, walk.scene.camera.fy, cam->rms_px);
  EXPECT_NEAR(cam->camera.fx / walk.scene.camera.fx, 1, 0.005);
  EXPECT_NEAR(cam->camera.fy / walk.scene.camera.fy, 1, 0.005);
  fs::remove_all(out);
}

TEST(CaptureViews, ASilentNodeIsAnErrorNamingTheFlag) {
  const std::string out = TempDir("silent");
  const FrameGrabber none = [](uint64_t, std::string* why) -> std::optional<GrabbedFrame> {
    *why = "no reply from tcp://127.0.0.1:5560 within 5 s (is birdseye-node running with --serve?)";
    return std::nullopt;
  };
  try {
    CaptureViews(Options(out, 10), none, stdout, false);
    FAIL() << "no error";
  } catch (const util::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("--node"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("tcp://127.0.0.1:5560"), std::string::npos) << e.what();
  }
  fs::remove_all(out);
}

TEST(CaptureViews, AFolderWithViewsIsRefused) {
  const std::string out = TempDir("full");
  fs::create_directories(out);
  cv::imwrite(out + "/view_001.png", cv::Mat(8, 8, CV_8UC1, cv::Scalar(0)));
  EXPECT_THROW(CaptureViews(Options(out, 10), {}, stdout, false), util::ConfigError);
  fs::remove_all(out);
}

TEST(CaptureOptions, CheckNamesTheFlag) {
  std::string why;
  CaptureOptions o = Options("/tmp/x", 30);
  EXPECT_TRUE(o.Check(&why)) << why;
  o.node = "127.0.0.1:5560";
  EXPECT_FALSE(o.Check(&why));
  EXPECT_EQ(why.rfind("--node", 0), 0u) << why;
  o = Options("/tmp/x", 1);
  EXPECT_FALSE(o.Check(&why));
  EXPECT_EQ(why.rfind("--count", 0), 0u) << why;
  o = Options("/tmp/x", 30);
  o.cell_grid = "8*6";
  EXPECT_FALSE(o.Check(&why));
  EXPECT_EQ(why.rfind("--cell-grid", 0), 0u) << why;
  o = Options("/tmp/x", 30);
  o.board = "circles";
  EXPECT_FALSE(o.Check(&why));
  EXPECT_EQ(why.rfind("--board", 0), 0u) << why;
  EXPECT_EQ(IntrinsicsCommand(Options("views", 30)),
            "birdseye-calib intrinsics --images views --board chessboard --cols 9 --rows 6 --square 0.04 --out camera.yaml");
}

}  // namespace
}  // namespace birdseye::calib
