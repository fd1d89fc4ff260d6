// The drift check on rendered frames of a simulated zone, against the simulator's true poses:
// an unmoved camera stays far under the threshold, a bump of 3 mm and 0.2 degrees reads as the
// floor shift the two true poses give, robots parked on tags change nothing, and a pose is
// adopted only once the window holds frames of the new mounting alone.
#include "node/drift_monitor.h"

#include <cmath>
#include <memory>
#include <utility>

#include <gtest/gtest.h>

#include "core/vision/tag_detector.h"
#include "node/node_run.h"
#include "sim/renderer.h"
#include "sim/scene.h"

namespace birdseye::node {
namespace {

// A zone scene, its renderers and a detector; frames at 2 Hz (the default drift rate).
class DriftScene {
 public:
  DriftScene() {
    sim::ZoneSceneOptions so;
    so.width = 960;
    so.height = 540;
    so.render.noise_sigma = 2.0;
    so.render.blur_sigma_px = 0.6;
    so.render.supersample = 2;
    scene_ = sim::MakeZoneScene(so);
    zone_.name = "drift";
    zone_.camera = scene_.camera;
    zone_.polygon_from_camera = scene_.polygon_from_camera;
    zone_.calibration_id = vision::CalibrationId(zone_);
  }
  // Renders frame k from polygon_from_camera with the robots at time k / 2 s (or `robots`), and
  // feeds the monitor its known-tag detections. True when the monitor checked.
  bool Feed(DriftMonitor* monitor, const geometry::Isometry3& polygon_from_camera, int k,
            const std::vector<sim::RobotState>* robots = nullptr) {
    const cv::Mat gray = Renderer(polygon_from_camera).Render(robots ? *robots : sim::RobotsAt(scene_, k * 0.5), k);
    std::vector<vision::TagDetection> known;
    for (const auto& d : detector_.Detect(gray)) {
      if (scene_.layout.KnownTagCorners(d.id)) known.push_back(d);
    }
    last_known_ = known.size();
    return monitor->Feed(gray, known, static_cast<int64_t>(k * 5e8));
  }
  // The true mounting bumped by 3 mm along x and 0.2 degrees of pitch.
  geometry::Isometry3 Bumped() const {
    sim::CameraBump b;
    b.t_s = 0;
    b.dx = 0.003;
    b.dpitch_deg = 0.2;
    return sim::BumpedPose(scene_.polygon_from_camera, {b}, 1.0);
  }
  const sim::ZoneScene& scene() const { return scene_; }
  const vision::Zone& zone() const { return zone_; }
  size_t last_known() const { return last_known_; }

 private:
  // The renderer of a pose (the static floor is drawn once per pose).
  const sim::ZoneRenderer& Renderer(const geometry::Isometry3& pose) {
    for (const auto& [p, r] : renderers_) {
      if (p.matrix() == pose.matrix()) return *r;
    }
    renderers_.emplace_back(pose, std::make_unique<sim::ZoneRenderer>(scene_.camera, pose, scene_.layout, scene_.options.render));
    return *renderers_.back().second;
  }
  std::vector<std::pair<geometry::Isometry3, std::unique_ptr<sim::ZoneRenderer>>> renderers_;
  sim::ZoneScene scene_;
  vision::Zone zone_;
  vision::TagDetector detector_;
  size_t last_known_ = 0;
};

DriftOptions TestOptions() {
  DriftOptions o;
  o.window_s = 3;  // 6 frames at 2 Hz
  return o;
}

TEST(DriftMonitor, OptionsCheckNamesTheFlag) {
  std::string why;
  EXPECT_TRUE(DriftOptions{}.Check(&why)) << why;
  DriftOptions o;
  o.rate_hz = -1;
  EXPECT_FALSE(o.Check(&why));
  EXPECT_NE(why.find("--drift-rate"), std::string::npos) << why;
  o = {};
  o.window_s = 0;
  EXPECT_FALSE(o.Check(&why));
  EXPECT_NE(why.find("--drift-window"), std::string::npos) << why;
  o = {};
  o.min_tags = 0;
  EXPECT_FALSE(o.Check(&why));
  EXPECT_NE(why.find("--drift-min-tags"), std::string::npos) << why;
  o = {};
  o.threshold_mm = 0;
  EXPECT_FALSE(o.Check(&why));
  EXPECT_NE(why.find("--moved-threshold"), std::string::npos) << why;
}

TEST(DriftMonitor, ToStringNamesEveryFlagAndTheNodesEchoHasThem) {
  DriftOptions o;
  o.auto_reregister = true;
  const std::string s = ToString(o);
  EXPECT_EQ(s, "drift-rate=2Hz drift-window=10s drift-min-tags=3 moved-threshold=3mm auto-reregister=true");
  NodeOptions n;
  n.drift = o;
  EXPECT_NE(ToString(n).find(s), std::string::npos) << ToString(n);
}

TEST(DriftMonitor, FloorShiftOfTwoPoses) {
  DriftScene s;
  const auto& camera = s.scene().camera;
  const geometry::Isometry3 a = s.scene().polygon_from_camera;
  EXPECT_EQ(FloorShiftRmsMm(camera, a, a), 0.0);
  // A pure shift along the floor moves every floor point by as much.
  geometry::Isometry3 b = a;
  b.translation().x() += 0.004;
  EXPECT_NEAR(FloorShiftRmsMm(camera, a, b), 4.0, 1e-9);
  // A turn of 0.2 degrees about a horizontal axis through the camera moves the floor under the
  // centre by height * angle (2.2 m * 3.49 mrad = 7.7 mm), more towards the edges.
  sim::CameraBump turn;
  turn.dpitch_deg = 0.2;
  const double shift = FloorShiftRmsMm(camera, a, sim::BumpedPose(a, {turn}, 0));
  EXPECT_GT(shift, 7.5);
  EXPECT_LT(shift, 10.0);
}

TEST(DriftMonitor, RateLimitsTheSampledFrames) {
  DriftScene s;
  DriftMonitor monitor(s.zone(), s.scene().layout, TestOptions());
  const sim::ZoneRenderer renderer(s.scene().camera, s.scene().polygon_from_camera, s.scene().layout, s.scene().options.render);
  const cv::Mat gray = renderer.Render({}, 0);
  int checks = 0;
  for (int f = 0; f < 60; ++f) checks += monitor.Feed(gray, {}, static_cast<int64_t>(f * 1e9 / 30));  // 2 s at 30 fps
  EXPECT_EQ(checks, 4);  // t = 0, 0.5, 1.0, 1.5 s
  EXPECT_EQ(monitor.report().tags, 0u);  // no tags: not measured
}

TEST(DriftMonitor, UnmovedCameraStaysFarUnderTheThreshold) {
  DriftScene s;
  DriftMonitor monitor(s.zone(), s.scene().layout, TestOptions());
  double largest = 0;
  for (int k = 0; k < 8; ++k) {
    ASSERT_TRUE(s.Feed(&monitor, s.scene().polygon_from_camera, k));
    ASSERT_GE(monitor.report().tags, 10u) << "frame " << k;
    largest = std::max(largest, monitor.report().drift_floor_mm);
  }
  const DriftReport& r = monitor.report();
  RecordProperty("largest_unmoved_drift_floor_mm", std::to_string(largest));
  std::printf("unmoved: drift_floor %.3f mm (largest %.3f), drift %.3f mm, %.3f px, live rms %.3f px, scatter %.3f px, %u tags\n",
              r.drift_floor_mm, largest, r.drift_mm, r.drift_px, r.live_rms_px, r.scatter_px, r.tags);
  EXPECT_LT(largest, 0.5);  // a sixth of the 3 mm threshold
  EXPECT_LT(r.drift_px, 0.2);
  EXPECT_EQ(r.tags, 12u);
  EXPECT_FALSE(monitor.ShouldReregister());
}

TEST(DriftMonitor, BumpReadsAsTheTrueFloorShift) {
  DriftScene s;
  DriftOptions o = TestOptions();
  o.auto_reregister = true;
  DriftMonitor monitor(s.zone(), s.scene().layout, o);
  const geometry::Isometry3 bumped = s.Bumped();
  const double truth_mm = FloorShiftRmsMm(s.scene().camera, s.scene().polygon_from_camera, bumped);
  bool mixed_window_adopted = false;
  for (int k = 0; k < 4; ++k) s.Feed(&monitor, s.scene().polygon_from_camera, k);
  for (int k = 4; k < 12; ++k) {
    s.Feed(&monitor, bumped, k);
    // While the window (3 s: the frame and the 6 before it) still holds frames from before the
    // bump, its corners scatter.
    if (k < 4 + 6 && monitor.ShouldReregister()) mixed_window_adopted = true;
  }
  const DriftReport& r = monitor.report();
  std::printf("bumped: drift_floor %.3f mm (truth %.3f), drift %.3f mm (truth 3), %.3f px, live rms %.3f px, scatter %.3f px\n",
              r.drift_floor_mm, truth_mm, r.drift_mm, r.drift_px, r.live_rms_px, r.scatter_px);
  EXPECT_NEAR(r.drift_floor_mm, truth_mm, 0.2 * truth_mm);
  EXPECT_GT(r.drift_px, 1.0);
  EXPECT_FALSE(mixed_window_adopted);
  ASSERT_TRUE(monitor.ShouldReregister());
  std::string why;
  const auto adopted = monitor.Reregistered(&why);
  ASSERT_TRUE(adopted) << why;
  EXPECT_LT(FloorShiftRmsMm(s.scene().camera, adopted->polygon_from_camera, bumped), 0.5);
  EXPECT_NE(adopted->calibration_id, s.zone().calibration_id);
  // Adopted: the drift against the new pose is back to noise.
  monitor.Reset(*adopted);
  for (int k = 12; k < 16; ++k) s.Feed(&monitor, bumped, k);
  EXPECT_LT(monitor.report().drift_floor_mm, 0.5);
  EXPECT_FALSE(monitor.ShouldReregister());
}

TEST(DriftMonitor, RobotsParkedOnTagsDoNotMatter) {
  DriftScene s;
  const geometry::Isometry3 bumped = s.Bumped();
  // Robots on tags 1 and 6 for the first half of the window, on 2 and 9 for the second: those
  // tags are hidden from some frames, and still counted from the others.
  auto parked_on = [&](int a, int b) {
    std::vector<sim::RobotState> robots;
    int i = 0;
    for (const int id : {a, b}) {
      const auto& t = s.scene().layout.floor_tags[id];
      robots.push_back({s.scene().layout.robots[i++].name, t.x + t.size / 2, t.y + t.size / 2, 0.3});
    }
    return robots;
  };
  const auto first = parked_on(1, 6), second = parked_on(2, 9);
  const std::vector<sim::RobotState> none;
  DriftMonitor clear(s.zone(), s.scene().layout, TestOptions()), hidden(s.zone(), s.scene().layout, TestOptions());
  size_t fewest_seen = 100;
  for (int k = 0; k < 6; ++k) {
    s.Feed(&clear, bumped, k, &none);
    s.Feed(&hidden, bumped, k, k < 3 ? &first : &second);
    fewest_seen = std::min(fewest_seen, s.last_known());
  }
  EXPECT_LE(fewest_seen, 10u);  // the robots did hide tags
  EXPECT_EQ(hidden.report().tags, 12u);
  EXPECT_NEAR(hidden.report().drift_floor_mm, clear.report().drift_floor_mm, 0.3);
  EXPECT_LT(hidden.report().live_rms_px, 0.5);
}

}  // namespace
}  // namespace birdseye::node
