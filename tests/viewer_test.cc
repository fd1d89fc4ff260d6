// The viewer under Xvfb with Mesa, as a person would see it: a scripted recording is replayed and
// screenshotted, and the robots must be at the right pixels in the image itself; the same
// timestamp gives the same image.
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "core/record/recorder.h"
#include "core/wire/schemas.h"
#include "core/wire/wire.h"
#include "tests/shell.h"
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
    const auto run = testing_util::Shell("xvfb-run -a -s '-screen 0 1024x768x24' " + Viewer() + " --replay " + Log() +
                                         " --time " + std::to_string(time_s) +
                                         " --no-panels --width 800 --height 600 --frames 3 --screenshot " + png);
    EXPECT_EQ(run.status, 0) << run.output;
    const auto brace = run.output.rfind('{');
    if (brace == std::string::npos) {
      ADD_FAILURE() << "no transform printed: " << run.output;
      return {};
    }
    *transform = nlohmann::json::parse(run.output.substr(brace));
    return cv::imread(png);
  }
  // The viewer with the test's field.
  static std::string Viewer() { return Bin() + " --field " + (dir_ / "field.yaml").string(); }
  static std::string Log() { return (dir_ / "log").string(); }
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

TEST_F(ViewerScreenshot, SyntheticRobotsAreOnTheirCirclesAndTheScreenshotRepeats) {
  if (std::system("command -v xvfb-run > /dev/null 2>&1") != 0) GTEST_SKIP() << "xvfb-run not installed";
  // Frame 30 of a screenshot is at t = 1 s: robot i on its circle at angle 0.5 + i rad, centres
  // and radii worked out by hand for the 4 x 3 m field.
  const double cx[] = {0.6, 1.636, 2.672}, cy[] = {0.45, 1.731, 0.912}, r[] = {0.2, 0.29, 0.38};
  cv::Mat images[2];
  for (int run = 0; run < 2; ++run) {
    const std::string png = (dir_ / ("synthetic_" + std::to_string(run) + ".png")).string();
    const auto out = testing_util::Shell("xvfb-run -a -s '-screen 0 1024x768x24' " + Viewer() +
                                         " --synthetic 3 --no-panels --width 800 --height 600 --frames 30 --screenshot " + png);
    ASSERT_EQ(out.status, 0) << out.output;
    const auto tf = nlohmann::json::parse(out.output.substr(out.output.rfind('{')));
    images[run] = cv::imread(png);
    ASSERT_FALSE(images[run].empty());
    const double s = tf["px_per_m"], u0 = tf["origin_u"], v0 = tf["origin_v"];
    for (int i = 0; i < 3; ++i) {
      const double a = 0.5 + i;
      const int u = static_cast<int>(std::lround(u0 + s * (cx[i] + r[i] * std::cos(a))));
      const int v = static_cast<int>(std::lround(v0 - s * (cy[i] + r[i] * std::sin(a))));
      const ImU32 c = viewer::RobotColor(i);
      const cv::Vec3i expected((c >> 16) & 0xff, (c >> 8) & 0xff, c & 0xff);
      EXPECT_LE(cv::norm(cv::Vec3i(images[run].at<cv::Vec3b>(v, u)) - expected, cv::NORM_INF), 3) << "r" << i + 1;
      // A quarter turn back along its circle it is not (only its trail).
      const int u_back = static_cast<int>(std::lround(u0 + s * (cx[i] + r[i] * std::cos(a - M_PI / 2))));
      const int v_back = static_cast<int>(std::lround(v0 - s * (cy[i] + r[i] * std::sin(a - M_PI / 2))));
      EXPECT_GT(cv::norm(cv::Vec3i(images[run].at<cv::Vec3b>(v_back, u_back)) - expected, cv::NORM_INF), 30) << "r" << i + 1;
    }
  }
  EXPECT_EQ(cv::norm(images[0], images[1], cv::NORM_INF), 0.0) << "the same frame must give the same image";
}

TEST_F(ViewerScreenshot, EffectiveOptionsAreEchoedOnceAtStartUp) {
  if (std::system("command -v xvfb-run > /dev/null 2>&1") != 0) GTEST_SKIP() << "xvfb-run not installed";
  const std::string png = (dir_ / "echo.png").string();
  const auto run = testing_util::Shell("xvfb-run -a -s '-screen 0 1024x768x24' " + Viewer() + " --replay " + Log() +
                                       " --time 0.5 --speed 2 --no-panels --width 640 --height 480 --frames 2 --screenshot " + png);
  ASSERT_EQ(run.status, 0) << run.output;
  const auto at = run.output.find("birdseye-viewer: field=");
  ASSERT_NE(at, std::string::npos) << run.output;
  EXPECT_EQ(run.output.find("birdseye-viewer: field=", at + 1), std::string::npos) << "echoed twice: " << run.output;
  const std::string line = run.output.substr(at, run.output.find('\n', at) - at);
  EXPECT_NE(line.find("feed=replay replay=" + Log() + " time=0.5s speed=2"), std::string::npos) << line;
  EXPECT_NE(line.find("window=640x480"), std::string::npos) << line;
  EXPECT_NE(line.find("panels=false"), std::string::npos) << line;
  // --log-level warn keeps it quiet.
  const auto quiet = testing_util::Shell("xvfb-run -a -s '-screen 0 1024x768x24' " + Viewer() + " --replay " + Log() +
                                         " --no-panels --frames 1 --log-level warn --screenshot " + png);
  ASSERT_EQ(quiet.status, 0) << quiet.output;
  EXPECT_EQ(quiet.output.find("birdseye-viewer: field="), std::string::npos) << quiet.output;
}

// Bad options and inputs stop the viewer before it opens a window (no display needed): exit 2
// and "birdseye-viewer: error: " naming the option or file and what was expected.
TEST_F(ViewerScreenshot, BadOptionsExitTwoNamingTheOption) {
  struct Case {
    std::string args, expected;
  };
  const Case cases[] = {
      {" --speed 0", "birdseye-viewer: error: --speed: expected 0.01..100"},
      {" --width 50", "birdseye-viewer: error: --width: expected 200..16384 px, got 50"},
      {" --log-level loud", "birdseye-viewer: error: --log-level: "},
      {" --replay " + Log() + " --synthetic 3", "birdseye-viewer: error: --replay, --node, --synthetic: expected at most one"},
      {" --replay " + Log() + " --time 9", "--time: expected 0..1.9"},
      {" --replay " + (dir_ / "nothing").string(), (dir_ / "nothing").string() + ": --replay: no MCAP file there"},
      {" --subscribe nonsense://x", "birdseye-viewer: error: nonsense://x: --subscribe: cannot connect"},
  };
  for (const auto& c : cases) {
    const auto run = testing_util::Shell("env -u DISPLAY " + Viewer() + c.args);
    EXPECT_EQ(run.status, 2) << c.args << ": " << run.output;
    EXPECT_NE(run.output.find(c.expected), std::string::npos) << c.args << ": " << run.output;
  }
  const auto no_field = testing_util::Shell("env -u DISPLAY " + Viewer() + "/missing.yaml");
  EXPECT_EQ(no_field.status, 2) << no_field.output;
  EXPECT_NE(no_field.output.find("birdseye-viewer: error: " + (dir_ / "field.yaml").string() + "/missing.yaml"), std::string::npos)
      << no_field.output;
  // Under systemd (JOURNAL_STREAM naming stderr, here a file) the line carries <3>, so that
  // `journalctl -p err` finds it; both the options' check and a file error.
  const std::string err = (dir_ / "stderr.txt").string();
  for (const std::string& args : {std::string(" --speed 0"), std::string("/missing.yaml")}) {
    // In braces: Shell joins the group's stderr to stdout, the viewer's goes to the file.
    testing_util::Shell(": > " + err + "; { JOURNAL_STREAM=$(stat -c %d:%i " + err + ") env -u DISPLAY " + Viewer() + args + " 2>>" + err + "; }");
    std::ifstream in(err);
    std::string line, error = "(no error line)";
    while (std::getline(in, line)) {
      if (line.find(": error: ") != std::string::npos) error = line;
    }
    EXPECT_EQ(error.rfind("<3>birdseye-viewer: error: ", 0), 0u) << args << ": " << error;
  }
}

}  // namespace
}  // namespace birdseye
