// The viewer under Xvfb with Mesa, as a person would see it: a scripted recording is replayed and
// screenshotted, and the robots must be at the right pixels in the image itself; the same
// timestamp gives the same image.
#include <cstdio>
#include <cstdlib>
#include <filesystem>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "core/record/recorder.h"
#include "core/wire/schemas.h"
#include "core/wire/wire.h"
#include "viewer/draw.h"

namespace birdseye {
namespace {

namespace fs = std::filesystem;

std::string Bin() {
  const char* dir = std::getenv("BIRDSEYE_BUILD_DIR");
  return (fs::path(dir ? dir : "build") / "viewer" / "birdseye-viewer").string();
}

struct Robot {
  const char* name;
  double x, y, yaw;
};
const Robot kRobots[] = {{"r1", 0.7, 0.6, 0.3}, {"r2", 2.9, 2.2, 2.0}, {"r3", 3.5, 0.5, -1.0}};
const double kBall[2] = {2.0, 0.5};

class ViewerScreenshot : public testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = fs::path(testing::TempDir()) / "viewer_test";
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    field::FieldLayout f;
    f.width = 4.0;
    f.length = 3.0;
    f.floor_tags.push_back({0, 0.16, 1.8, 1.4, 0});
    for (int i = 0; i < 3; ++i) f.robots.push_back({kRobots[i].name, 100 + i, 0.1, 0.1, 0, 0.1});
    field::SaveFieldLayout((dir_ / "field.yaml").string(), f);
    record::RecorderOptions o;
    o.dir = (dir_ / "log").string();
    record::Recorder r(o);
    std::string why;
    ASSERT_TRUE(r.Start(&why)) << why;
    const auto s = wire::SchemaFor(wire::SchemaId::kWorldState);
    const int ch = r.AddChannel(wire::kTopicWorld, s.name, s.encoding, s.data);
    for (int64_t k = 0; k < 60; ++k) {
      messages::WorldState w;
      w.t_ns = 5'000'000'000 + k * 33'333'333;
      for (int i = 0; i < 3; ++i) {
        messages::Track t;
        t.robot = kRobots[i].name;
        t.tag = 100 + i;
        // Robots creep towards their final place so trails exist; at 1.0 s they are there.
        const double lag = std::max(0.0, 1.0 - k / 30.0);
        t.x = kRobots[i].x - 0.3 * lag;
        t.y = kRobots[i].y;
        t.yaw = kRobots[i].yaw;
        t.cov_xy = Eigen::Matrix2d::Identity() * 1e-8;
        t.yaw_var = 1e-6;
        t.state = messages::TrackState::kConfirmed;
        w.tracks.push_back(t);
      }
      r.Write(ch, w.t_ns, w.t_ns, wire::Encode(w));
    }
    // r1 believes itself 0.4 m right of where it is and sees a ball at (2.0, 0.5), at 1.0 s.
    const auto bs = wire::SchemaFor(wire::SchemaId::kBelief);
    const int bch = r.AddChannel(wire::kTopicBelief, bs.name, bs.encoding, bs.data);
    messages::Belief b;
    b.robot = "r1";
    b.t_ns = 5'000'000'000 + 30 * 33'333'333;
    b.has_pose = true;
    b.x = kRobots[0].x + 0.4;
    b.y = kRobots[0].y;
    b.objects = {{"ball", kBall[0], kBall[1]}};
    r.Write(bch, b.t_ns, b.t_ns, wire::Encode(b));
    r.Close();
  }

  // Runs the viewer headless; returns the image and the map transform it printed.
  static cv::Mat Shoot(const std::string& name, double time_s, nlohmann::json* transform) {
    const std::string png = (dir_ / name).string();
    const std::string cmd = "xvfb-run -a -s '-screen 0 1024x768x24' " + Bin() + " --field " + (dir_ / "field.yaml").string() +
                            " --replay " + (dir_ / "log").string() + " --time " + std::to_string(time_s) +
                            " --no-panels --width 800 --height 600 --frames 3 --screenshot " + png + " 2>&1";
    FILE* p = popen(cmd.c_str(), "r");
    std::string out;
    char buf[4096];
    size_t n;
    while ((n = fread(buf, 1, sizeof(buf), p)) > 0) out.append(buf, n);
    const int status = pclose(p);
    EXPECT_EQ(status, 0) << out;
    const auto brace = out.rfind('{');
    if (brace == std::string::npos) {
      ADD_FAILURE() << "no transform printed: " << out;
      return {};
    }
    *transform = nlohmann::json::parse(out.substr(brace));
    return cv::imread(png);
  }
  static fs::path dir_;
};
fs::path ViewerScreenshot::dir_;

TEST_F(ViewerScreenshot, RobotsAppearAtTheirPixels) {
  if (std::system("command -v xvfb-run > /dev/null 2>&1") != 0) GTEST_SKIP() << "xvfb-run not installed";
  nlohmann::json tf;
  const cv::Mat img = Shoot("at_1s.png", 1.0, &tf);
  ASSERT_FALSE(img.empty());
  EXPECT_EQ(img.cols, 800);
  EXPECT_EQ(img.rows, 600);
  const double s = tf["px_per_m"], u0 = tf["origin_u"], v0 = tf["origin_v"];
  for (int i = 0; i < 3; ++i) {
    const int u = static_cast<int>(std::lround(u0 + s * kRobots[i].x));
    const int v = static_cast<int>(std::lround(v0 - s * kRobots[i].y));
    ASSERT_TRUE(u >= 0 && v >= 0 && u < img.cols && v < img.rows) << kRobots[i].name;
    const ImU32 c = viewer::RobotColor(i);
    const cv::Vec3b expected(static_cast<uchar>((c >> 16) & 0xff), static_cast<uchar>((c >> 8) & 0xff), static_cast<uchar>(c & 0xff));
    const cv::Vec3b got = img.at<cv::Vec3b>(v, u);
    EXPECT_LE(cv::norm(cv::Vec3i(got) - cv::Vec3i(expected), cv::NORM_INF), 3) << kRobots[i].name << " at " << u << "," << v;
    // 0.3 m to the left (where it came from) the marker is not: only its trail.
    const int u_away = static_cast<int>(std::lround(u0 + s * (kRobots[i].x - 0.3)));
    const cv::Vec3b away = img.at<cv::Vec3b>(v + 12, u_away);
    EXPECT_GT(cv::norm(cv::Vec3i(away) - cv::Vec3i(expected), cv::NORM_INF), 30) << kRobots[i].name;
  }
}

TEST_F(ViewerScreenshot, BeliefsAreDrawnBesideTheTruth) {
  if (std::system("command -v xvfb-run > /dev/null 2>&1") != 0) GTEST_SKIP() << "xvfb-run not installed";
  nlohmann::json tf;
  const cv::Mat img = Shoot("belief_1s.png", 1.0, &tf);
  ASSERT_FALSE(img.empty());
  const double s = tf["px_per_m"], u0 = tf["origin_u"], v0 = tf["origin_v"];
  auto at = [&](double x, double y) {
    return img.at<cv::Vec3b>(static_cast<int>(std::lround(v0 - s * y)), static_cast<int>(std::lround(u0 + s * x)));
  };
  // The believed ball is a magenta square at its place.
  EXPECT_LE(cv::norm(cv::Vec3i(at(kBall[0], kBall[1])) - cv::Vec3i(255, 0, 255), cv::NORM_INF), 3);
  // The believed pose's ring: r1's colour 9 px from the believed centre (below it, clear of the
  // heading tick and the line to the truth).
  const ImU32 c = viewer::RobotColor(0);
  const cv::Vec3i expected((c >> 16) & 0xff, (c >> 8) & 0xff, c & 0xff);
  const int u = static_cast<int>(std::lround(u0 + s * (kRobots[0].x + 0.4))), v = static_cast<int>(std::lround(v0 - s * kRobots[0].y));
  int best = 255;
  for (int dv = 7; dv <= 11; ++dv) best = std::min<int>(best, cv::norm(cv::Vec3i(img.at<cv::Vec3b>(v + dv, u)) - expected, cv::NORM_INF));
  EXPECT_LE(best, 40) << "ring of the believed pose";
  // 0.9 s later (beliefs older than 0.5 s are not shown) it is gone.
  const cv::Mat later = Shoot("belief_gone.png", 1.9, &tf);
  EXPECT_GT(cv::norm(cv::Vec3i(later.at<cv::Vec3b>(static_cast<int>(std::lround(v0 - s * kBall[1])), static_cast<int>(std::lround(u0 + s * kBall[0])))) -
                         cv::Vec3i(255, 0, 255), cv::NORM_INF), 50);
}

TEST_F(ViewerScreenshot, SameTimestampGivesTheSameImage) {
  if (std::system("command -v xvfb-run > /dev/null 2>&1") != 0) GTEST_SKIP() << "xvfb-run not installed";
  nlohmann::json a, b, c;
  const cv::Mat first = Shoot("t07_a.png", 0.7, &a), second = Shoot("t07_b.png", 0.7, &b), other = Shoot("t02.png", 0.2, &c);
  ASSERT_FALSE(first.empty());
  ASSERT_FALSE(second.empty());
  ASSERT_FALSE(other.empty());
  EXPECT_EQ(cv::norm(first, second, cv::NORM_INF), 0.0);
  EXPECT_GT(cv::norm(first, other, cv::NORM_L1), 1000.0) << "a different time must look different";
}

}  // namespace
}  // namespace birdseye
