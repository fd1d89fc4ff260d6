// The floor survey on the simulated 6-zone room (sim::MakeWorld's defaults, 3 x 2 cameras, the
// demo's room):
// each camera's floor rendered exactly, tags detected and refined as birdseye-calib does, and
// the whole floor solved from two hand-surveyed corner tags. Truth: the world's layout and
// mountings.
#include <algorithm>
#include <cstdio>
#include <filesystem>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "calib/survey.h"
#include "core/vision/zone.h"
#include "sim/renderer.h"
#include "sim/world.h"

namespace birdseye {
namespace {

struct Figures {
  double max_tag_mm = 0, mean_tag_mm = 0, max_yaw_mrad = 0, max_camera_mm = 0, max_sigma_mm = 0;
  double max_error_over_sigma = 0;  // per tag
  int solved = 0;
};

// The layout as a person starts the survey: only the anchors have a position.
field::FieldLayout HandSurveyed(const field::FieldLayout& truth, const std::vector<int>& anchors) {
  field::FieldLayout layout = truth;
  for (auto& t : layout.floor_tags) {
    if (std::find(anchors.begin(), anchors.end(), t.id) == anchors.end()) t = {t.id, t.size, 0, 0, 0, false};
  }
  return layout;
}

// Renders `frames` floor views per camera (into *images when given), surveys them with `anchors`
// the only tags given a position, and measures the solution against the world's truth.
Figures SurveyWorld(const sim::World& world, int frames, const std::vector<int>& anchors, calib::SurveyResult* out,
                    std::vector<cv::Mat>* images = nullptr) {
  const vision::TagDetector detector;
  std::vector<calib::SurveyCamera> cameras;
  for (const auto& cam : world.cameras) {
    const sim::ZoneRenderer renderer(cam.camera, cam.polygon_from_camera, world.layout, world.options.render);
    calib::SurveyCamera sc;
    sc.name = cam.name;
    sc.camera = cam.camera;
    for (int f = 0; f < frames; ++f) {
      const cv::Mat floor = renderer.Render({}, f);
      if (images && f == 0) images->push_back(floor);
      sc.frames.push_back(calib::ObserveFloorTags(floor, cam.camera, world.layout, detector, {}));
    }
    cameras.push_back(sc);
  }
  std::string why;
  const auto r = calib::SurveyFloor(HandSurveyed(world.layout, anchors), cameras, {}, {}, &why);
  EXPECT_TRUE(r) << why;
  Figures f;
  if (!r) return f;
  for (size_t t = 0; t < world.layout.floor_tags.size(); ++t) {
    const auto& truth = world.layout.floor_tags[t];
    const auto& got = r->tags[t];
    if (got.status == calib::TagStatus::kAnchor) continue;
    EXPECT_EQ(got.status, calib::TagStatus::kSolved) << "tag " << truth.id;
    if (got.status != calib::TagStatus::kSolved) continue;
    const double mm = 1000 * (got.tag.PolygonFromTag().translation() - truth.PolygonFromTag().translation()).norm();
    f.max_tag_mm = std::max(f.max_tag_mm, mm);
    f.mean_tag_mm += mm;
    f.max_yaw_mrad = std::max(f.max_yaw_mrad, 1000 * std::abs(geometry::WrapAngle(got.tag.yaw - truth.yaw)));
    f.max_sigma_mm = std::max(f.max_sigma_mm, got.tag.sigma_mm);
    f.max_error_over_sigma = std::max(f.max_error_over_sigma, mm / got.tag.sigma_mm);
    ++f.solved;
  }
  f.mean_tag_mm /= std::max(1, f.solved);
  for (size_t c = 0; c < world.cameras.size(); ++c) {
    EXPECT_TRUE(r->cameras[c].connected) << world.cameras[c].name;
    const double mm =
        1000 * (r->cameras[c].polygon_from_camera.translation() - world.cameras[c].polygon_from_camera.translation()).norm();
    f.max_camera_mm = std::max(f.max_camera_mm, mm);
  }
  std::printf("%d tags solved: max %.3f mm, mean %.3f mm, yaw max %.3f mrad, sigma max %.3f mm, error/sigma max %.2f; "
              "camera centres max %.3f mm; RMS %.4f px over %d corners, %d iterations\n",
              f.solved, f.max_tag_mm, f.mean_tag_mm, f.max_yaw_mrad, f.max_sigma_mm, f.max_error_over_sigma, f.max_camera_mm,
              r->rms_px, r->corners, r->iterations);
  if (out) *out = *r;
  return f;
}

// The ties MakeWorld adds: the floor tags after the six under each camera.
bool IsRowTie(const sim::World& world, int id) { return id >= 6 * static_cast<int>(world.cameras.size()); }

TEST(SurveyWorld, TwoCornerAnchorsPutEveryTagOfTheStockRoomWithin2mm) {
  // MakeWorld's defaults as they are (the demo's room): 36 tags under the cameras, neighbours in
  // a row sharing two, and 6 ties in the strip the two rows share, two under each column, so both
  // corner anchors hold every zone. Measured: max 0.67 mm, mean 0.22 mm, camera centres max 1.9 mm.
  const sim::World world = sim::MakeWorld({});
  const int last_under_a_camera = 6 * static_cast<int>(world.cameras.size()) - 1;
  ASSERT_EQ(world.layout.floor_tags.size(), 42u);
  calib::SurveyResult r;
  std::vector<cv::Mat> images;
  const Figures f = SurveyWorld(world, 1, {0, last_under_a_camera}, &r, &images);
  EXPECT_EQ(f.solved, static_cast<int>(world.layout.floor_tags.size()) - 2);
  EXPECT_LT(f.max_tag_mm, 2.0);
  EXPECT_LT(f.max_camera_mm, 3.0);
  EXPECT_LT(f.max_error_over_sigma, 4.0);
  ASSERT_EQ(r.groups.size(), 1u);
  EXPECT_EQ(r.groups[0].anchors, (std::vector<int>{0, last_under_a_camera}));
  for (const auto& t : r.tags) {
    if (IsRowTie(world, t.id)) EXPECT_EQ(t.cameras.size(), 2u) << "tie " << t.id << " is seen by the cameras above and below";
  }
  // The files a person would survey from, for birdseye-calib survey by hand: the field with only
  // the anchors surveyed, each zone file (true intrinsics, its pose 3 cm off) and its floor view.
  namespace fs = std::filesystem;
  const fs::path dir = fs::path(testing::TempDir()) / "survey_world";
  fs::create_directories(dir);
  field::SaveFieldLayout((dir / "field.yaml").string(), HandSurveyed(world.layout, {0, last_under_a_camera}));
  for (size_t c = 0; c < world.cameras.size(); ++c) {
    vision::Zone z;
    z.name = world.cameras[c].name;
    z.camera = world.cameras[c].camera;
    z.polygon_from_camera = world.cameras[c].polygon_from_camera;
    z.polygon_from_camera.translation() += Eigen::Vector3d(0.03, 0, 0);
    z.calibration_id = vision::CalibrationId(z);
    vision::SaveZone((dir / (z.name + ".yaml")).string(), z);
    cv::imwrite((dir / (z.name + ".png")).string(), images[c]);
  }
  std::printf("wrote the world's survey files to %s\n", dir.c_str());
}

TEST(SurveyWorld, RowsWithoutTiesHangOnOneAnchorEach) {
  // The stock room with its ties taken up: the two rows share no floor tag, so each hangs on the
  // anchor in its own corner and its rotation on that one tag's yaw. Not within 2 mm, but the
  // survey says so (two groups, one anchor each) and its sigmas cover the error. Measured: max
  // 11.9 mm, mean 4.7 mm, sigma max 8.9 mm, error/sigma <= 1.5.
  sim::World world = sim::MakeWorld({});
  auto& tags = world.layout.floor_tags;
  tags.erase(std::remove_if(tags.begin(), tags.end(), [&](const field::FloorTag& t) { return IsRowTie(world, t.id); }), tags.end());
  const int last = tags.back().id;
  calib::SurveyResult r;
  const Figures f = SurveyWorld(world, 1, {0, last}, &r);
  EXPECT_EQ(f.solved, static_cast<int>(tags.size()) - 2);
  ASSERT_EQ(r.groups.size(), 2u);
  EXPECT_EQ(r.groups[0].cameras, (std::vector<std::string>{"zone1", "zone2", "zone3"}));
  EXPECT_EQ(r.groups[0].anchors, std::vector<int>{0});
  EXPECT_EQ(r.groups[1].anchors, std::vector<int>{last});
  EXPECT_LT(f.max_error_over_sigma, 3.0);
  EXPECT_GT(f.max_sigma_mm, 2.0);  // it knows
}

TEST(SurveyWorld, NoisyBlurredFramesStillWithin2mm) {
  // The demo's rendering (noise 1.5 grey levels, blur 0.6 px, 2 x 2 supersamples), 4 frames per
  // camera, the stock room. A few blurred tags' corners are biased by ~0.3 px (zone6 registers 4.9 mm
  // off even on the true layout); the Huber loss at 0.2 px keeps them from bending the floor.
  // Measured: max 1.01 mm, mean 0.44 mm, camera centres max 5.1 mm.
  sim::WorldOptions o;
  o.render.supersample = 2;
  o.render.noise_sigma = 1.5;
  o.render.blur_sigma_px = 0.6;
  const sim::World world = sim::MakeWorld(o);
  calib::SurveyResult r;
  const Figures f = SurveyWorld(world, 4, {0, 35}, &r);
  EXPECT_EQ(f.solved, static_cast<int>(world.layout.floor_tags.size()) - 2);
  EXPECT_LT(f.max_tag_mm, 2.0);
  EXPECT_LT(f.max_camera_mm, 8.0);
}

}  // namespace
}  // namespace birdseye
