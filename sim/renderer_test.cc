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

}  // namespace
}  // namespace birdseye::sim
