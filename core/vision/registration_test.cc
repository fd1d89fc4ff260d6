#include "core/vision/registration.h"

#include <random>

#include <Eigen/Geometry>
#include <gtest/gtest.h>

namespace birdseye::vision {
namespace {

struct Scene {
  geometry::CameraModel camera;
  geometry::Isometry3 polygon_from_camera;
  field::FieldLayout layout;
};

Scene Make(geometry::LensModel model) {
  Scene s;
  s.camera.model = model;
  s.camera.width = 1280;
  s.camera.height = 720;
  s.camera.fx = s.camera.fy = model == geometry::LensModel::kFisheye ? 560 : 880;
  s.camera.cx = 639.7;
  s.camera.cy = 361.2;
  s.camera.distortion = model == geometry::LensModel::kFisheye ? std::vector<double>{0.03, -0.01, 0.002, 0}
                                                               : std::vector<double>{-0.1, 0.02, 0.0005, 0.0002, 0.0};
  Eigen::Matrix3d nadir;
  nadir << 1, 0, 0, 0, -1, 0, 0, 0, -1;
  s.polygon_from_camera.linear() = Eigen::AngleAxisd(0.08, Eigen::Vector3d(0.3, 1, 0).normalized()).toRotationMatrix() * nadir;
  s.polygon_from_camera.translation() = Eigen::Vector3d(1.5, 1.0, 2.1);
  int id = 0;
  for (double y : {0.5, 1.0, 1.4}) {
    for (double x : {0.6, 1.2, 1.8, 2.3}) s.layout.floor_tags.push_back({id++, 0.12, x, y, 0.1 * id});
  }
  // One landmark standing on the floor, facing +y.
  field::LandmarkTag wall;
  wall.id = 40;
  wall.size = 0.15;
  wall.polygon_from_tag.linear() = Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitX()).toRotationMatrix();
  wall.polygon_from_tag.translation() = Eigen::Vector3d(1.5, 0.25, 0.2);
  s.layout.landmarks.push_back(wall);
  return s;
}

std::vector<ObservedTag> Observe(const Scene& s, double noise_px, uint32_t seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0, noise_px);
  std::vector<ObservedTag> out;
  const auto camera_from_polygon = s.polygon_from_camera.inverse();
  std::vector<int> ids;
  for (const auto& t : s.layout.floor_tags) ids.push_back(t.id);
  ids.push_back(40);
  for (int id : ids) {
    ObservedTag o;
    o.id = id;
    const auto corners = *s.layout.KnownTagCorners(id);
    for (int k = 0; k < 4; ++k) {
      o.corners.pixels[k] = *s.camera.Project(camera_from_polygon * corners[k]) + Eigen::Vector2d(noise(rng), noise(rng));
      o.corners.normalized[k] = *s.camera.Undistort(o.corners.pixels[k]);
    }
    out.push_back(o);
  }
  return out;
}

class RegistrationBothLenses : public testing::TestWithParam<geometry::LensModel> {};

TEST_P(RegistrationBothLenses, ExactCornersGiveTheExactPose) {
  const Scene s = Make(GetParam());
  std::string why;
  const auto reg = RegisterCamera(s.camera, s.layout, Observe(s, 0, 1), {}, &why);
  ASSERT_TRUE(reg) << why;
  EXPECT_LT((reg->polygon_from_camera.translation() - s.polygon_from_camera.translation()).norm(), 1e-7);
  EXPECT_LT(Eigen::AngleAxisd(reg->polygon_from_camera.linear() * s.polygon_from_camera.linear().transpose()).angle(), 1e-8);
  EXPECT_LT(reg->rms_px, 1e-5);
  EXPECT_EQ(reg->tags.size(), 13u);
  ASSERT_TRUE(reg->polygon_from_image);
}

TEST_P(RegistrationBothLenses, MovedTagIsRejectedAndNamed) {
  Scene s = Make(GetParam());
  auto observed = Observe(s, 0.05, 2);
  // Tag 5 was knocked 4 cm out of place after the survey: its corners no longer agree.
  field::FieldLayout moved = s.layout;
  moved.floor_tags[5].x += 0.04;
  std::string why;
  const auto reg = RegisterCamera(s.camera, moved, observed, {}, &why);
  ASSERT_TRUE(reg) << why;
  for (const auto& t : reg->tags) {
    EXPECT_EQ(t.inlier, t.id != 5) << "tag " << t.id;
    if (t.id == 5) EXPECT_GT(t.rms_mm, 30);
    else EXPECT_LT(t.rms_mm, 1.0);
  }
  EXPECT_LT((reg->polygon_from_camera.translation() - s.polygon_from_camera.translation()).norm(), 0.002);
}

INSTANTIATE_TEST_SUITE_P(Lenses, RegistrationBothLenses,
                         testing::Values(geometry::LensModel::kPinhole, geometry::LensModel::kFisheye));

TEST(Registration, NoKnownTagIsAnError) {
  const Scene s = Make(geometry::LensModel::kPinhole);
  std::string why;
  EXPECT_FALSE(RegisterCamera(s.camera, s.layout, {}, {}, &why));
  EXPECT_NE(why.find("no floor or landmark tag"), std::string::npos);
}

}  // namespace
}  // namespace birdseye::vision
