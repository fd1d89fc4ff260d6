#include "sim/renderer.h"

#include <cstdio>
#include <map>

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

namespace birdseye::sim {
namespace {

// FNV-1a over the pixels: a fingerprint of an 8-bit frame.
uint64_t Fingerprint(const cv::Mat& image) {
  uint64_t h = 1469598103934665603ull;
  for (int v = 0; v < image.rows; ++v) {
    const uint8_t* row = image.ptr<uint8_t>(v);
    for (int u = 0; u < image.cols * image.channels(); ++u) h = (h ^ row[u]) * 1099511628211ull;
  }
  return h;
}

// Every real-camera effect is off by default: a zone frame with robots, a noisy blurred one and
// a board view render exactly as before they existed (fingerprints taken at commit ba8f0c8).
TEST(ZoneRenderer, DefaultsRenderTheIdealImagesBitForBit) {
  ZoneSceneOptions o;
  o.width = 320;
  o.height = 240;
  const ZoneScene scene = MakeZoneScene(o);
  const ZoneRenderer ideal(scene.camera, scene.polygon_from_camera, scene.layout, o.render);
  RenderOptions noisy = o.render;
  noisy.noise_sigma = 1.5;
  noisy.blur_sigma_px = 0.6;
  noisy.supersample = 2;
  const ZoneRenderer rough(scene.camera, scene.polygon_from_camera, scene.layout, noisy);
  BoardSpec board;
  const auto poses = BoardPoses(scene.camera, board, 1, 3);
  ASSERT_EQ(poses.size(), 1u);
  const uint64_t got[3] = {Fingerprint(ideal.Render(RobotsAt(scene, 0.7), 4)), Fingerprint(rough.Render(RobotsAt(scene, 1.3), 9)),
                           Fingerprint(RenderBoardView(RayMap(scene.camera), poses[0], board, o.render, 2))};
  EXPECT_EQ(got[0], 13218702814623841180ull);
  EXPECT_EQ(got[1], 3637386580262852054ull);
  EXPECT_EQ(got[2], 14587623949904791626ull);
}

}  // namespace
}  // namespace birdseye::sim

namespace birdseye::sim {
namespace {

// One robot whose 0.3 m tag drives straight along its own x axis at `speed` m/s from the view
// centre, turned by 10 degrees to the image columns (so that its edges cross the supersamples).
struct Mover {
  ZoneScene scene;
  double speed = 1.5, yaw = 10 * M_PI / 180, x0 = 0, y0 = 0;
  explicit Mover(double readout_s) {
    ZoneSceneOptions o;
    o.robots = 1;
    o.robot_tag_size = 0.3;
    o.width = 320;  // a narrow lens: the tag spans ~100 px, its border cells ~10 px
    o.height = 240;
    o.hfov_deg = 25;
    o.readout_time_s = readout_s;
    o.render.supersample = 8;
    scene = MakeZoneScene(o);
    x0 = scene.layout.width / 2 - 0.15;
    y0 = scene.layout.length / 2;
  }
  RobotState At(double t) const { return {"r1", x0 + speed * t * std::cos(yaw), y0 + speed * t * std::sin(yaw), yaw}; }
  RobotsOverTime Robots() const {
    return [this](double t) { return std::vector<RobotState>{At(t)}; };
  }
  // Image column where the black square's left edge (tag x = -size / 2) crosses the centre of
  // row v with the robot at `state`: exact lens model, bisection to 1e-6 px.
  double EdgeU(const RobotState& state, double v) const {
    const field::Robot& robot = scene.layout.robots[0];
    const auto tag_x = [&](double u) {
      const Eigen::Vector3d d = scene.polygon_from_camera.linear() * scene.camera.Undistort({u, v})->homogeneous();
      const Eigen::Vector3d o = scene.polygon_from_camera.translation();
      const Eigen::Vector3d p = o + d * (robot.height - o.z()) / d.z();
      return std::cos(state.yaw) * (p.x() - state.x) + std::sin(state.yaw) * (p.y() - state.y) + robot.size / 2;
    };
    const geometry::Isometry3 camera_from_polygon = scene.polygon_from_camera.inverse();
    double lo = scene.camera.Project(camera_from_polygon * Eigen::Vector3d(state.x - robot.size, state.y, robot.height))->x();
    double hi = scene.camera.Project(camera_from_polygon * Eigen::Vector3d(state.x, state.y, robot.height))->x();
    for (int i = 0; i < 60; ++i) {
      const double mid = (lo + hi) / 2;
      (tag_x(mid) < 0 ? lo : hi) = mid;
    }
    return (lo + hi) / 2;
  }
  // The rows the edge crosses, between the tag's centre rows.
  std::pair<int, int> Rows(const RobotState& state) const {
    const geometry::Isometry3 camera_from_polygon = scene.polygon_from_camera.inverse();
    const double h = scene.layout.robots[0].height, half = 0.1;
    const double a = scene.camera.Project(camera_from_polygon * Eigen::Vector3d(state.x, state.y - half, h))->y();
    const double b = scene.camera.Project(camera_from_polygon * Eigen::Vector3d(state.x, state.y + half, h))->y();
    return {static_cast<int>(std::min(a, b)), static_cast<int>(std::max(a, b))};
  }
};

// The edge's position in row v from the area it leaves white between columns a and b (white on
// the left, black on the right): box-filtered pixels keep the area, so this is exact up to the
// supersampling and 8-bit rounding.
double MeasuredEdgeU(const cv::Mat& image, int v, int a, int b, const RenderOptions& r) {
  double black_px = 0;
  for (int u = a; u <= b; ++u) black_px += (r.white - image.at<uint8_t>(v, u)) / (r.white - r.black);
  return b + 0.5 - black_px;
}

// Rolling shutter: every row sees the moving tag where the exact geometry puts it at that row's
// own time (frame time + v / (height - 1) x readout), not at the frame's time.
TEST(ZoneRenderer, ARollingShutterRendersEachRowAtItsOwnTime) {
  const Mover m(0.030);
  const ZoneRenderer renderer(m.scene.camera, m.scene.polygon_from_camera, m.scene.layout, m.scene.options.render);
  const double t0 = 0.01;
  const cv::Mat frame = renderer.Render(m.Robots(), t0, 3);
  const auto [first, last] = m.Rows(m.At(t0));
  double worst_px = 0, worst_global_px = 0;
  const int h = m.scene.camera.height;
  for (int v = first; v <= last; v += std::max(1, (last - first) / 6)) {
    const double t_row = t0 + 0.030 * v / (h - 1);
    const double truth = m.EdgeU(m.At(t_row), v);
    const int a = static_cast<int>(truth) - 5, b = static_cast<int>(truth) + 5;
    const double got = MeasuredEdgeU(frame, v, a, b, m.scene.options.render);
    worst_px = std::max(worst_px, std::abs(got - truth));
    worst_global_px = std::max(worst_global_px, std::abs(got - m.EdgeU(m.At(t0), v)));
  }
  std::printf("rolling shutter: worst edge error %.4f px (%.2f px from the frame-time edge)\n", worst_px, worst_global_px);
  EXPECT_LT(worst_px, 0.05);
  EXPECT_GT(worst_global_px, 2.0);  // the rows really moved
}

// The blur of a row's edge over the exposure: as wide as the edge travels in it, centred where
// it is at mid-exposure. For uniform motion the edge's derivative is a box of that width,
// convolved with the pixel twice (integration, then differencing): variance L^2/12 + 2/12.
struct BlurredEdge {
  double centre_px = 0, width_px = 0;
};
BlurredEdge MeasureBlur(const cv::Mat& image, int v, int a, int b, const RenderOptions& r) {
  double sum = 0, sum_u = 0, sum_uu = 0;
  for (int u = a; u < b; ++u) {
    const double d = (image.at<uint8_t>(v, u) - double(image.at<uint8_t>(v, u + 1))) / (r.white - r.black);
    const double at = u + 0.5;
    sum += d;
    sum_u += d * at;
    sum_uu += d * at * at;
  }
  const double mean = sum_u / sum, var = sum_uu / sum - mean * mean;
  return {mean, std::sqrt(std::max(0.0, 12 * var - 2))};
}

TEST(ZoneRenderer, MotionBlurIsAsWideAsTheEdgeTravelsInTheExposure) {
  Mover m(0);
  m.scene.options.render.exposure_s = 0.010;
  for (const int samples : {0, 64}) {
    RenderOptions r = m.scene.options.render;
    r.exposure_samples = samples;
    const ZoneRenderer renderer(m.scene.camera, m.scene.polygon_from_camera, m.scene.layout, r);
    const double t0 = 0.02;
    const cv::Mat frame = renderer.Render(m.Robots(), t0, 1);
    const auto [first, last] = m.Rows(m.At(t0));
    double worst_width = 0, worst_centre = 0, travel = 0;
    for (int v = first; v <= last; v += std::max(1, (last - first) / 4)) {
      const double start = m.EdgeU(m.At(t0), v), end = m.EdgeU(m.At(t0 + r.exposure_s), v);
      const double mid = m.EdgeU(m.At(t0 + r.exposure_s / 2), v);
      const BlurredEdge e = MeasureBlur(frame, v, static_cast<int>(start) - 5, static_cast<int>(end) + 6, r);
      travel = std::abs(end - start);
      worst_width = std::max(worst_width, std::abs(e.width_px - travel));
      worst_centre = std::max(worst_centre, std::abs(e.centre_px - mid));
    }
    std::printf("blur (%d samples, auto %d): travel %.3f px, worst width error %.4f px, worst centre error %.4f px\n", samples,
                renderer.ExposureSamples(m.Robots(), t0), travel, worst_width, worst_centre);
    EXPECT_GT(travel, 4.0);
    EXPECT_LT(worst_width, 0.1) << samples << " samples";
    EXPECT_LT(worst_centre, 0.05) << samples << " samples";
  }
}

// Vignetting 1 is cos^4 of the ray's angle: each pixel's level over the unvignetted one.
TEST(Finish, VignettingFallsOffAsCosToTheFourth) {
  ZoneSceneOptions o;
  o.robots = 0;
  o.width = 320;
  o.height = 240;
  const ZoneScene scene = MakeZoneScene(o);
  RenderOptions r = o.render;
  const cv::Mat plain = ZoneRenderer(scene.camera, scene.polygon_from_camera, scene.layout, r).Render(std::vector<RobotState>{}, 0);
  r.vignetting = 1;
  const cv::Mat dim = ZoneRenderer(scene.camera, scene.polygon_from_camera, scene.layout, r).Render(std::vector<RobotState>{}, 0);
  double worst = 0, corner_ratio = 1;
  for (int v = 2; v < o.height; v += 17) {
    for (int u = 2; u < o.width; u += 23) {
      if (plain.at<uint8_t>(v, u) < 100) continue;  // rounding would dominate the ratio
      const Eigen::Vector2d n = *scene.camera.Undistort({double(u), double(v)});
      const double cos2 = 1 / (1 + n.squaredNorm()), expected = cos2 * cos2;
      const double ratio = dim.at<uint8_t>(v, u) / double(plain.at<uint8_t>(v, u));
      worst = std::max(worst, std::abs(ratio - expected));
      corner_ratio = std::min(corner_ratio, ratio);
    }
  }
  std::printf("vignetting: darkest sampled pixel at %.3f of its level, worst error %.4f\n", corner_ratio, worst);
  EXPECT_LT(worst, 0.01);
  EXPECT_LT(corner_ratio, 0.6);
}

// Gain noise: sigma^2 = (gain x read_noise)^2 + gain x level x 255 / full_well (+ 1/12 of
// rounding), measured on the white paper (230) and the floor.
TEST(Finish, NoiseGrowsWithGainAsTheSensorModelSays) {
  ZoneSceneOptions o;
  o.robots = 0;
  o.width = 320;
  o.height = 240;
  const ZoneScene scene = MakeZoneScene(o);
  const ZoneRenderer clean(scene.camera, scene.polygon_from_camera, scene.layout, o.render);
  const cv::Mat truth = clean.Render(std::vector<RobotState>{}, 0);
  double previous = 0;
  for (const double gain : {1.0, 2.0, 4.0}) {  // higher gains clip the white at 255
    RenderOptions r = o.render;
    r.gain = gain;
    const cv::Mat noisy = ZoneRenderer(scene.camera, scene.polygon_from_camera, scene.layout, r).Render(std::vector<RobotState>{}, 5);
    double sum = 0, sum2 = 0, expected = 0;
    int n = 0;
    for (int v = 0; v < truth.rows; ++v) {
      for (int u = 0; u < truth.cols; ++u) {
        const int level = truth.at<uint8_t>(v, u);
        if (level != 230) continue;
        const double e = noisy.at<uint8_t>(v, u) - double(level);
        sum += e, sum2 += e * e, ++n;
        expected += std::pow(gain * r.read_noise, 2) + gain * level * 255 / r.full_well + 1.0 / 12;
      }
    }
    const double sigma = std::sqrt(sum2 / n - std::pow(sum / n, 2)), want = std::sqrt(expected / n);
    std::printf("gain %g: noise sigma %.3f grey levels on white (model %.3f, %d px)\n", gain, sigma, want, n);
    EXPECT_NEAR(sigma, want, 0.05 * want) << "gain " << gain;
    EXPECT_GT(sigma, previous);
    previous = sigma;
  }
}

// JPEG at quality 100 is nearly lossless, at 50 measurably not.
TEST(Finish, JpegLosesDetailAsTheQualityDrops) {
  ZoneSceneOptions o;
  o.robots = 0;
  o.width = 320;
  o.height = 240;
  const ZoneScene scene = MakeZoneScene(o);
  const cv::Mat lossless = ZoneRenderer(scene.camera, scene.polygon_from_camera, scene.layout, o.render).Render(std::vector<RobotState>{}, 0);
  std::map<int, double> mean_abs;
  for (const int q : {100, 90, 50}) {
    RenderOptions r = o.render;
    r.jpeg_quality = q;
    const cv::Mat jpeg = ZoneRenderer(scene.camera, scene.polygon_from_camera, scene.layout, r).Render(std::vector<RobotState>{}, 0);
    mean_abs[q] = cv::norm(jpeg, lossless, cv::NORM_L1) / lossless.total();
    std::printf("JPEG %d: mean |difference| %.3f grey levels, max %.0f\n", q, mean_abs[q], cv::norm(jpeg, lossless, cv::NORM_INF));
  }
  EXPECT_LT(mean_abs[100], 0.5);
  EXPECT_GT(mean_abs[50], 3 * mean_abs[100]);
  EXPECT_GT(mean_abs[50], mean_abs[90]);
}

// Defocus: a disc PSF keeps the image's brightness and spreads a straight edge as a disc's
// projection does (variance R^2 / 4, plus the pixel twice).
TEST(Finish, DefocusSpreadsAnEdgeAsADiscDoes) {
  Mover m(0);
  RenderOptions r = m.scene.options.render;
  r.defocus_px = 3;
  const cv::Mat sharp = ZoneRenderer(m.scene.camera, m.scene.polygon_from_camera, m.scene.layout, m.scene.options.render)
                            .Render(std::vector<RobotState>{m.At(0)}, 0);
  const cv::Mat soft = ZoneRenderer(m.scene.camera, m.scene.polygon_from_camera, m.scene.layout, r).Render(std::vector<RobotState>{m.At(0)}, 0);
  EXPECT_NEAR(cv::mean(soft)[0], cv::mean(sharp)[0], 0.1);
  const auto [first, last] = m.Rows(m.At(0));
  const int v = (first + last) / 2;
  const double edge = m.EdgeU(m.At(0), v);
  const BlurredEdge e = MeasureBlur(soft, v, static_cast<int>(edge) - 6, static_cast<int>(edge) + 6, r);
  // width_px is sqrt(12 var - 2): for a disc, 12 var - 2 = 3 R^2.
  const double radius = e.width_px / std::sqrt(3.0);
  std::printf("defocus 3 px: edge spread gives a disc of %.3f px, centre %.3f px off\n", radius, e.centre_px - edge);
  EXPECT_NEAR(radius, 3.0, 0.15);
  EXPECT_NEAR(e.centre_px, edge, 0.05);
}

// A robot's tag mounted higher than the field file says is seen where the pipeline, believing
// the file's height, puts it: the ray to the tag centre met at the wrong height.
TEST(ZoneRenderer, ATagHigherThanTheFieldFileSaysIsMisplacedAsTheGeometrySays) {
  ZoneSceneOptions o;
  o.robots = 1;
  o.render.supersample = 2;
  o.render.tag_height_error = 0.02;
  const ZoneScene scene = MakeZoneScene(o);
  const ZoneRenderer renderer(scene.camera, scene.polygon_from_camera, scene.layout, o.render);
  EXPECT_DOUBLE_EQ(renderer.drawn_layout().robots[0].height, scene.layout.robots[0].height + 0.02);
  const RobotState state{"r1", scene.layout.width / 2 + 0.5, scene.layout.length / 2 + 0.3, 0.4};
  vision::Zone zone;
  zone.camera = scene.camera;
  zone.polygon_from_camera = scene.polygon_from_camera;
  pipeline::ZonePipeline pipe(zone, scene.layout, {});
  const auto result = pipe.Feed({renderer.Render(std::vector<RobotState>{state}, 0), 0, 0, "sim"});
  ASSERT_EQ(result.robots.size(), 1u);
  const Eigen::Vector3d c = scene.polygon_from_camera.translation();
  const double h = scene.layout.robots[0].height;
  // The true centre at h + 0.02 along the ray from c, met at h.
  const Eigen::Vector2d expected =
      c.head<2>() + (Eigen::Vector2d(state.x, state.y) - c.head<2>()) * (c.z() - h) / (c.z() - h - 0.02);
  const Eigen::Vector2d got(result.robots[0].pose.x, result.robots[0].pose.y);
  std::printf("tag 20 mm high: off by %.2f mm, geometry says %.2f mm, differ by %.3f mm\n",
              1000 * (got - Eigen::Vector2d(state.x, state.y)).norm(), 1000 * (expected - Eigen::Vector2d(state.x, state.y)).norm(),
              1000 * (got - expected).norm());
  EXPECT_LT((got - expected).norm(), 0.5e-3);
  EXPECT_GT((got - Eigen::Vector2d(state.x, state.y)).norm(), 5e-3);
}

// A tag printed 3 % large spans 3 % more pixels; a tilted one is still found.
TEST(ZoneRenderer, PrintScaleAndTiltChangeTheTagAsDrawn) {
  ZoneSceneOptions o;
  o.robots = 1;
  o.render.supersample = 2;
  const ZoneScene scene = MakeZoneScene(o);
  const RobotState state{"r1", scene.layout.width / 2, scene.layout.length / 2, 0.3};
  const auto edge_px = [&](const RenderOptions& r) {
    const ZoneRenderer renderer(scene.camera, scene.polygon_from_camera, scene.layout, r);
    vision::TagDetector detector;
    for (const auto& d : detector.Detect(renderer.Render(std::vector<RobotState>{state}, 0))) {
      if (d.id == scene.layout.robots[0].tag) return (d.corners[0] - d.corners[2]).norm();
    }
    return 0.0;
  };
  RenderOptions r = o.render;
  const double nominal = edge_px(r);
  r.tag_scale = 1.03;
  const double scaled = edge_px(r);
  r.tag_scale = 1;
  r.tag_tilt_deg = 20;
  const double tilted = edge_px(r);
  ASSERT_GT(nominal, 0);
  EXPECT_NEAR(scaled / nominal, 1.03, 0.005);
  EXPECT_GT(tilted, 0);
  EXPECT_GT(std::abs(tilted - nominal), 0.5);
}

// The floor tags are drawn off their surveyed positions by the seeded error; the scene's layout
// (what the pipeline gets) keeps them, and every renderer of the same seed draws the same floor.
TEST(ZoneRenderer, FloorTagsAreDrawnOffTheirSurveyedPositions) {
  ZoneSceneOptions o;
  o.robots = 0;
  o.width = 320;
  o.height = 240;
  o.render.survey_sigma = 0.002;
  const ZoneScene scene = MakeZoneScene(o);
  const ZoneRenderer a(scene.camera, scene.polygon_from_camera, scene.layout, scene.options.render);
  const ZoneRenderer b(scene.camera, scene.polygon_from_camera, scene.layout, scene.options.render);
  double sum2 = 0;
  int n = 0;
  for (size_t i = 0; i < scene.layout.floor_tags.size(); ++i) {
    const auto& drawn = a.drawn_layout().floor_tags[i];
    EXPECT_EQ(drawn.x, b.drawn_layout().floor_tags[i].x);
    sum2 += std::pow(drawn.x - scene.layout.floor_tags[i].x, 2) + std::pow(drawn.y - scene.layout.floor_tags[i].y, 2);
    n += 2;
  }
  const double rms = std::sqrt(sum2 / n);
  std::printf("survey error: rms %.3f mm over %d coordinates (sigma 2 mm)\n", 1000 * rms, n);
  EXPECT_GT(rms, 0.001);
  EXPECT_LT(rms, 0.0035);
  EXPECT_EQ(MakeZoneScene(o).layout.floor_tags[0].x, scene.layout.floor_tags[0].x);
}

TEST(RenderOptions, CheckNamesTheOptionOutOfRange) {
  const auto why = [](auto set) {
    RenderOptions r;
    set(&r);
    std::string reason;
    EXPECT_FALSE(r.Check(&reason));
    return reason;
  };
  EXPECT_NE(why([](RenderOptions* r) { r->jpeg_quality = 101; }).find("--jpeg (jpeg_quality)"), std::string::npos);
  EXPECT_NE(why([](RenderOptions* r) { r->gain = 0.5; }).find("--gain (gain)"), std::string::npos);
  EXPECT_NE(why([](RenderOptions* r) { r->exposure_s = -1; }).find("--exposure (exposure)"), std::string::npos);
  EXPECT_NE(why([](RenderOptions* r) { r->vignetting = 2; }).find("--vignetting"), std::string::npos);
  EXPECT_NE(why([](RenderOptions* r) { r->tag_scale = 0; }).find("--tag-scale"), std::string::npos);
  EXPECT_NE(why([](RenderOptions* r) { r->survey_sigma = std::nan(""); }).find("--survey-sigma"), std::string::npos);
  EXPECT_TRUE(RenderOptions{}.Check(nullptr));
}

}  // namespace
}  // namespace birdseye::sim
