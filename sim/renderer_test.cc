#include "sim/renderer.h"

#include <gtest/gtest.h>

#include "core/pipeline/zone_pipeline.h"
#include "core/vision/tag_detector.h"
#include "sim/scene.h"

namespace birdseye::sim {
namespace {

TEST(RayMap, InterpolatedRaysMatchExactUndistortion) {
  ZoneSceneOptions o;
  for (auto model : {geometry::LensModel::kPinhole, geometry::LensModel::kFisheye}) {
    o.model = model;
    o.hfov_deg = model == geometry::LensModel::kFisheye ? 120 : 70;
    const ZoneScene scene = MakeZoneScene(o);
    const RayMap rays(scene.camera);
    double worst_px = 0;
    for (double v = 3.3; v < o.height - 3; v += 37.1) {
      for (double u = 2.7; u < o.width - 3; u += 41.3) {
        Eigen::Vector2d n;
        ASSERT_TRUE(rays.At(u, v, &n));
        worst_px = std::max(worst_px, (scene.camera.Distort(n) - Eigen::Vector2d(u, v)).norm());
      }
    }
    EXPECT_LT(worst_px, 2e-3) << geometry::ToString(model);
  }
}

TEST(ZoneRenderer, TagsLandWhereTheLensModelProjectsThem) {
  ZoneSceneOptions o;
  o.robots = 0;
  const ZoneScene scene = MakeZoneScene(o);
  const ZoneRenderer renderer(scene.camera, scene.polygon_from_camera, scene.layout, o.render);
  const cv::Mat frame = renderer.Render({}, 0);
  vision::TagDetector detector;
  const auto detections = detector.Detect(frame);
  ASSERT_EQ(detections.size(), scene.layout.floor_tags.size());
  const geometry::Isometry3 camera_from_polygon = scene.polygon_from_camera.inverse();
  double sum = 0;
  int n = 0;
  for (const auto& d : detections) {
    const auto corners = *scene.layout.KnownTagCorners(d.id);
    for (int k = 0; k < 4; ++k) {
      const auto p = scene.camera.Project(camera_from_polygon * corners[k]);
      ASSERT_TRUE(p);
      const Eigen::Vector2d e = d.corners[k] - *p;
      EXPECT_LT(e.norm(), 0.5) << "tag " << d.id << " corner " << k << " error " << e.transpose();
      sum += e.norm();
      ++n;
    }
  }
  // libapriltag's own corners, distortion bends ignored: sub-pixel, not exact.
  EXPECT_LT(sum / n, 0.25);
}

// The pipeline hands on the raw detections of the floor tags it sees (for the camera preview and
// the drift check), exactly as the detector gave them, and none of the robots'.
TEST(ZoneRenderer, ThePipelineReportsTheFloorTagsItSees) {
  ZoneSceneOptions o;
  o.robots = 3;
  const ZoneScene scene = MakeZoneScene(o);
  const ZoneRenderer renderer(scene.camera, scene.polygon_from_camera, scene.layout, o.render);
  const cv::Mat frame = renderer.Render(RobotsAt(scene, 0.5), 0);
  vision::Zone zone;
  zone.camera = scene.camera;
  zone.polygon_from_camera = scene.polygon_from_camera;
  pipeline::ZonePipeline pipe(zone, scene.layout, {});
  const auto result = pipe.Feed({frame, 0, 0, "sim"});
  ASSERT_FALSE(result.robots.empty());
  vision::TagDetector detector;
  std::vector<vision::TagDetection> floor;
  for (const auto& d : detector.Detect(frame)) {
    if (!scene.layout.FindRobot(d.id)) floor.push_back(d);
  }
  ASSERT_EQ(result.known_detections.size(), floor.size());
  ASSERT_EQ(result.known_tags.size(), floor.size());
  for (size_t i = 0; i < floor.size(); ++i) {
    EXPECT_EQ(result.known_detections[i].id, floor[i].id);
    EXPECT_EQ(result.known_tags[i], floor[i].id);
    for (int k = 0; k < 4; ++k) EXPECT_EQ(result.known_detections[i].corners[k], floor[i].corners[k]);
  }
}

}  // namespace
}  // namespace birdseye::sim
