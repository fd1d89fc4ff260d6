// Zone registration pooled over live frames, against the simulator's true camera pose: a tag
// hidden on half the frames still counts, the tags hidden on all of them and those out of view
// are listed as never seen.
#include "calib/zone_calib.h"

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "sim/renderer.h"
#include "sim/scene.h"

namespace birdseye::calib {
namespace {

sim::ZoneScene Scene() {
  sim::ZoneSceneOptions o;
  o.width = 800;
  o.height = 450;
  o.robots = 0;
  o.seed = 3;
  o.render.supersample = 2;
  o.render.noise_sigma = 1.5;
  o.render.blur_sigma_px = 0.5;
  return sim::MakeZoneScene(o);
}

// Paints over a tag (and a margin round it) in the floor's grey, as a person standing on it.
void Hide(cv::Mat* gray, const sim::ZoneScene& scene, int id) {
  const auto corners = *scene.layout.KnownTagCorners(id);
  const Eigen::Vector3d centre = (corners[0] + corners[1] + corners[2] + corners[3]) / 4;
  std::vector<cv::Point> poly;
  for (const auto& c : corners) {
    const auto p = scene.camera.Project(scene.polygon_from_camera.inverse() * (centre + 1.6 * (c - centre)));
    poly.emplace_back(cvRound(p->x()), cvRound(p->y()));
  }
  cv::fillConvexPoly(*gray, poly, cv::Scalar(140));
}

double CentreErrorMm(const vision::Zone& zone, const sim::ZoneScene& scene) {
  return (zone.polygon_from_camera.translation() - scene.polygon_from_camera.translation()).norm() * 1e3;
}

double RotationErrorDeg(const vision::Zone& zone, const sim::ZoneScene& scene) {
  const Eigen::AngleAxisd d(zone.polygon_from_camera.linear().transpose() * scene.polygon_from_camera.linear());
  return d.angle() * 180 / M_PI;
}

TEST(CalibrateZoneFromFrames, ATagHiddenOnHalfTheFramesCountsAndTheNeverSeenAreListed) {
  sim::ZoneScene scene = Scene();
  const sim::ZoneRenderer renderer(scene.camera, scene.polygon_from_camera, scene.layout, scene.options.render);
  // A surveyed tag far outside the view, which no frame can show.
  field::FieldLayout layout = scene.layout;
  field::FloorTag far;
  far.id = 50;
  far.size = 0.12;
  far.x = -30;
  far.y = -30;
  layout.floor_tags.push_back(far);
  ZoneCalibOptions options;
  std::vector<FrameObservation> frames;
  const int kFrames = 6;
  for (int f = 0; f < kFrames; ++f) {
    cv::Mat gray = renderer.Render({}, f);
    Hide(&gray, scene, 7);             // always hidden
    if (f % 2) Hide(&gray, scene, 5);  // hidden on every other frame
    frames.push_back(ObserveFrame(scene.camera, layout, gray, options));
    for (const auto& o : frames.back().observed) {
      EXPECT_NE(o.id, 7) << "frame " << f;
      if (f % 2) {
        EXPECT_NE(o.id, 5) << "frame " << f;
      }
    }
  }
  std::string why;
  const auto r = CalibrateZoneFromFrames(scene.camera, layout, frames, options, &why);
  ASSERT_TRUE(r) << why;
  EXPECT_EQ(r->frames, kFrames);
  EXPECT_EQ(r->frames_seen.at(5), kFrames / 2);
  EXPECT_EQ(r->frames_seen.at(0), kFrames);
  EXPECT_EQ(r->frames_seen.count(7), 0u);
  EXPECT_NE(std::find(r->zone.tags_used.begin(), r->zone.tags_used.end(), 5), r->zone.tags_used.end()) << "tag 5 not used";
  EXPECT_EQ(r->zone.tags_used.size(), 11u);
  EXPECT_EQ(r->unseen.in_view, std::vector<int>{7});
  EXPECT_EQ(r->unseen.out_of_view, std::vector<int>{50});
  EXPECT_LT(CentreErrorMm(r->zone, scene), 2.0);
  EXPECT_LT(RotationErrorDeg(r->zone, scene), 0.05);
}

TEST(PoolObservations, AveragesEachTagOverTheFramesItWasSeenIn) {
  auto tag = [](int id, double x, bool refined) {
    vision::ObservedTag t;
    t.id = id;
    t.corners.refined = refined;
    for (int k = 0; k < 4; ++k) {
      t.corners.pixels[k] = Eigen::Vector2d(x + k, 2 * x);
      t.corners.normalized[k] = Eigen::Vector2d(x / 100, k / 100.0);
    }
    return t;
  };
  std::vector<FrameObservation> frames(3);
  frames[0].observed = {tag(4, 10, true), tag(2, 1, true)};
  frames[1].observed = {tag(4, 12, false)};
  frames[2].observed = {tag(4, 14, true)};
  std::map<int, int> seen;
  const auto pooled = PoolObservations(frames, &seen);
  ASSERT_EQ(pooled.size(), 2u);
  EXPECT_EQ(pooled[0].id, 2);
  EXPECT_EQ(pooled[0].corners.pixels[3], Eigen::Vector2d(4, 2));
  EXPECT_TRUE(pooled[0].corners.refined);
  EXPECT_EQ(pooled[1].id, 4);
  EXPECT_NEAR(pooled[1].corners.pixels[1].x(), 13, 1e-12);
  EXPECT_NEAR(pooled[1].corners.pixels[1].y(), 24, 1e-12);
  EXPECT_NEAR(pooled[1].corners.normalized[0].x(), 0.12, 1e-12);
  EXPECT_FALSE(pooled[1].corners.refined) << "one of its frames was not refined";
  EXPECT_EQ(seen, (std::map<int, int>{{2, 1}, {4, 3}}));
}

TEST(PoolObservations, AFrameFarFromTheTagsMedianIsLeftOut) {
  auto tag = [](double x) {
    vision::ObservedTag t;
    t.id = 9;
    t.corners.refined = true;
    for (int k = 0; k < 4; ++k) {
      t.corners.pixels[k] = Eigen::Vector2d(x + 10 * k, 50);
      t.corners.normalized[k] = Eigen::Vector2d(x / 1000, 0.05);
    }
    return t;
  };
  std::vector<FrameObservation> frames(4);
  frames[0].observed = {tag(100.0)};
  frames[1].observed = {tag(100.2)};
  frames[2].observed = {tag(104.0)};  // half covered: its corners pulled 4 px
  frames[3].observed = {tag(100.1)};
  std::map<int, int> seen;
  const auto pooled = PoolObservations(frames, &seen);
  ASSERT_EQ(pooled.size(), 1u);
  EXPECT_NEAR(pooled[0].corners.pixels[0].x(), 100.1, 1e-9);
  EXPECT_NEAR(pooled[0].corners.normalized[0].x(), 0.1001, 1e-12);
  EXPECT_EQ(seen.at(9), 4);
  // Two frames: nothing to tell the odd one by, both averaged.
  frames.resize(2);
  frames[1].observed = {tag(104.0)};
  EXPECT_NEAR(PoolObservations(frames)[0].corners.pixels[0].x(), 102.0, 1e-9);
}

TEST(CalibrateZoneFromFrames, NoFramesIsAnError) {
  const sim::ZoneScene scene = Scene();
  std::string why;
  EXPECT_FALSE(CalibrateZoneFromFrames(scene.camera, scene.layout, {}, ZoneCalibOptions{}, &why));
  EXPECT_EQ(why, "no frames");
}

}  // namespace
}  // namespace birdseye::calib
