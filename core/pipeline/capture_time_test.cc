#include "core/pipeline/capture_time.h"

#include <cmath>
#include <cstdio>

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include "core/field/field_layout.h"
#include "core/geometry/pose.h"
#include "core/vision/tag_mapper.h"

namespace birdseye::pipeline {
namespace {

TEST(CaptureTime, RowInstantIsFrameTimePlusRowShareOfReadoutPlusHalfExposure) {
  const FrameTiming t{720, 0.030, 0.004};
  const int64_t frame = 1'000'000'000;
  // Hand-computed: row / 719 x 30 ms + 2 ms.
  EXPECT_EQ(RowInstantNs(frame, 0, t), frame + 2'000'000);
  EXPECT_EQ(RowInstantNs(frame, 719, t), frame + 32'000'000);
  EXPECT_EQ(RowInstantNs(frame, 359.5, t), frame + 17'000'000);
  EXPECT_EQ(RowInstantNs(frame, 100, t), frame + 2'000'000 + 4'172'462);  // 100 / 719 x 30 ms = 4.172462 ms
  // Rows outside the image are clamped to it.
  EXPECT_EQ(RowInstantNs(frame, -5, t), frame + 2'000'000);
  EXPECT_EQ(RowInstantNs(frame, 900, t), frame + 32'000'000);
  // A global shutter: only the exposure; neither: the frame's time.
  EXPECT_EQ(RowInstantNs(frame, 500, FrameTiming{720, 0, 0.004}), frame + 2'000'000);
  EXPECT_EQ(RowInstantNs(frame, 500, FrameTiming{720, 0, 0}), frame);
}

TEST(CaptureTime, TimingComesFromTheOptionsOverTheCameraAndFromTheFrameOverTheOptions) {
  geometry::CameraModel camera;
  camera.height = 480;
  camera.readout_time_s = 0.025;
  CaptureTimingOptions o;
  FrameTiming t = TimingOf(o, camera, 0);
  EXPECT_EQ(t.rows, 480);
  EXPECT_EQ(t.readout_s, 0.025);  // the zone's camera
  EXPECT_EQ(t.exposure_s, 0);
  o.readout_time_s = 0;  // --readout-time 0: a global shutter whatever the camera file says
  o.exposure_time_s = 0.008;
  t = TimingOf(o, camera, 0);
  EXPECT_EQ(t.readout_s, 0);
  EXPECT_EQ(t.exposure_s, 0.008);  // --exposure-time when the frame brings none
  EXPECT_EQ(TimingOf(o, camera, 0.002).exposure_s, 0.002);  // the frame's own
}

TEST(CaptureTime, OptionsOutOfRangeNameTheFlag) {
  std::string why;
  EXPECT_TRUE(CaptureTimingOptions{}.Check(&why));
  EXPECT_TRUE((CaptureTimingOptions{0, 0}.Check(&why)));
  EXPECT_TRUE((CaptureTimingOptions{1, 1}.Check(&why)));
  EXPECT_FALSE((CaptureTimingOptions{1.5, 0}.Check(&why)));
  EXPECT_NE(why.find("--readout-time: expected 0..1 s"), std::string::npos) << why;
  EXPECT_FALSE((CaptureTimingOptions{-0.5, 0}.Check(&why)));
  EXPECT_NE(why.find("--readout-time"), std::string::npos) << why;
  EXPECT_FALSE((CaptureTimingOptions{0.02, -0.001}.Check(&why)));
  EXPECT_NE(why.find("--exposure-time: expected 0..1 s"), std::string::npos) << why;
  EXPECT_FALSE((CaptureTimingOptions{0.02, std::nan("")}.Check(&why)));
  EXPECT_NE(why.find("--exposure-time"), std::string::npos) << why;
}

TEST(CaptureTime, TagCentreRowIsWhereTheDiagonalsCross) {
  // A square: its centre.
  EXPECT_NEAR(TagCentreRow({Eigen::Vector2d(10, 50), {50, 50}, {50, 10}, {10, 10}}), 30, 1e-12);
  // A trapezoid (perspective): the diagonals (0,100)-(60,0) and (100,100)-(40,0) cross at
  // s = 5/6 along the first (60 s = 100 - 60 s), row 100 - 500/6 = 16.67, not at the corners'
  // mean row 50: the centre of a tilted square lies towards its far, short edge.
  EXPECT_NEAR(TagCentreRow({Eigen::Vector2d(0, 100), {100, 100}, {60, 0}, {40, 0}}), 100 - 500.0 / 6, 1e-12);
  // Degenerate (all corners on one point): the mean.
  EXPECT_NEAR(TagCentreRow({Eigen::Vector2d(5, 7), {5, 7}, {5, 7}, {5, 7}}), 7, 1e-12);
}

// --- A rolling-shutter camera seen through exact geometry (no renderer) ---

vision::Zone MakeZone() {
  vision::Zone z;
  auto& c = z.camera;
  c.width = 1280;
  c.height = 720;
  c.fx = c.fy = 900;
  c.cx = 641.5;
  c.cy = 358.25;
  c.distortion = {-0.12, 0.03, 0.0004, -0.0003, 0.0};
  c.readout_time_s = 0.030;
  Eigen::Matrix3d nadir;
  nadir << 1, 0, 0, 0, -1, 0, 0, 0, -1;
  z.polygon_from_camera.linear() = Eigen::AngleAxisd(0.06, Eigen::Vector3d(1, 0.4, 0).normalized()).toRotationMatrix() * nadir;
  z.polygon_from_camera.translation() = Eigen::Vector3d(2.0, 1.5, 2.2);
  return z;
}

// A tag moving at constant velocity and turn rate.
struct Motion {
  double x0, y0, yaw0;  // at t = 0: m, m, rad
  double vx, vy, w;     // m/s, m/s, rad/s
  double X(double t) const { return x0 + vx * t; }
  double Y(double t) const { return y0 + vy * t; }
  double Yaw(double t) const { return yaw0 + w * t; }
};

constexpr double kTagSize = 0.1, kTagHeight = 0.08;

// Corner k's raw pixel as a rolling shutter records it: the tag where it was at the instant its
// own row was exposed (mid-exposure), solved by fixed-point iteration on the row.
Eigen::Vector2d CornerPixel(const vision::Zone& z, const Motion& m, int k, const FrameTiming& timing) {
  const auto corners = field::TagCornersInTag(kTagSize);
  const auto camera_from_polygon = z.polygon_from_camera.inverse();
  double row = z.camera.height / 2.0;
  Eigen::Vector2d px;
  for (int i = 0; i < 50; ++i) {
    const double t = RowInstantNs(0, row, timing) * 1e-9;
    const Eigen::Vector3d p =
        Eigen::Vector3d(m.X(t), m.Y(t), kTagHeight) + Eigen::AngleAxisd(m.Yaw(t), Eigen::Vector3d::UnitZ()) * corners[k];
    px = *z.camera.Project(camera_from_polygon * p);
    if (std::abs(px.y() - row) < 1e-9) break;
    row = px.y();
  }
  return px;
}

struct Stamped {
  vision::TagPose pose;
  double t_s;  // the detection's instant
};

// The pipeline's path for one detection: raw corners -> undistorted -> mapped; stamped at the
// centre row.
Stamped Detect(const vision::Zone& z, const Motion& m, const FrameTiming& timing) {
  std::array<Eigen::Vector2d, 4> px, normalized;
  for (int k = 0; k < 4; ++k) {
    px[k] = CornerPixel(z, m, k, timing);
    normalized[k] = *z.camera.Undistort(px[k]);
  }
  const auto pose = vision::MapRobotTag(z, normalized, kTagHeight, {});
  EXPECT_TRUE(pose);
  return {*pose, RowInstantNs(0, TagCentreRow(px), timing) * 1e-9};
}

TEST(CaptureTime, PerDetectionInstantsRemoveTheRollingShutterError) {
  const vision::Zone z = MakeZone();
  const FrameTiming timing = TimingOf({}, z.camera, 0.004);  // 30 ms readout (the camera's), 4 ms exposure
  double worst_own = 0, least_frame = 1e9;
  // Robots at 2 m/s in four directions, at places from the top to the bottom of the image.
  for (double y0 : {1.9, 1.5, 1.1, 0.9}) {
    for (double x0 : {1.2, 2.0, 2.8}) {
      for (double heading : {0.0, 1.5708, 3.1416, -0.8}) {
        const Motion m{x0, y0, heading, 2 * std::cos(heading), 2 * std::sin(heading), 0};
        const Stamped s = Detect(z, m, timing);
        const double own_mm = std::hypot(s.pose.x - m.X(s.t_s), s.pose.y - m.Y(s.t_s)) * 1e3;
        const double frame_mm = std::hypot(s.pose.x - m.X(0), s.pose.y - m.Y(0)) * 1e3;
        worst_own = std::max(worst_own, own_mm);
        if (y0 < 1.6) least_frame = std::min(least_frame, frame_mm);  // rows past the top third
      }
    }
  }
  std::printf("2 m/s, 30 ms readout, 4 ms exposure: own-instant worst %.4f mm; frame-time least %.1f mm\n", worst_own,
              least_frame);
  EXPECT_LT(worst_own, 0.1);
  EXPECT_GT(least_frame, 10);
}

// Issue 13's question: does correcting the corners for the motion within one tag's rows pay?
// Centre-row stamping leaves the skew of the tag over its own rows (each corner seen at its own
// instant). Measured here at 2 m/s and 3 rad/s under a 30 ms readout (0.1 m tag, 2.2 m high
// camera, 900 px focal length): position 0.138 mm worst (translation alone 0.004 mm; it is the
// spin during the tag's ~1.7 ms of rows combined with the motion), yaw 17.8 mrad worst (the
// shear of a tag moving across rows; spinning in place 0.005 mrad). Bounds assert those
// figures; a correction needs the robot's velocity, which the node does not have.
TEST(CaptureTime, MotionWithinOneTagLeavesAnEighthOfAMillimetreAndADegreeAtTwoMetresASecond) {
  const vision::Zone z = MakeZone();
  const FrameTiming timing = TimingOf({}, z.camera, 0.004);
  double worst_mm = 0, worst_yaw = 0, worst_yaw_still = 0;
  for (double y0 : {1.9, 1.5, 1.1, 0.9}) {
    for (double x0 : {1.2, 2.0, 2.8}) {
      for (double heading : {0.0, 0.7854, 1.5708, 3.1416, -0.8}) {
        for (double yaw0 : {0.0, 0.5, 2.0}) {
          for (double w : {3.0, -3.0}) {
            const Motion m{x0, y0, yaw0, 2 * std::cos(heading), 2 * std::sin(heading), w};
            const Stamped s = Detect(z, m, timing);
            worst_mm = std::max(worst_mm, std::hypot(s.pose.x - m.X(s.t_s), s.pose.y - m.Y(s.t_s)) * 1e3);
            worst_yaw = std::max(worst_yaw, std::abs(geometry::WrapAngle(s.pose.yaw - m.Yaw(s.t_s))));
            const Motion spin_only{x0, y0, yaw0, 0, 0, w};
            const Stamped still = Detect(z, spin_only, timing);
            worst_yaw_still = std::max(worst_yaw_still, std::abs(geometry::WrapAngle(still.pose.yaw - spin_only.Yaw(still.t_s))));
          }
        }
      }
    }
  }
  std::printf("2 m/s + 3 rad/s, 30 ms readout: centre-row stamping leaves position %.4f mm, yaw %.3f mrad "
              "(spinning in place: %.3f mrad)\n",
              worst_mm, worst_yaw * 1e3, worst_yaw_still * 1e3);
  EXPECT_GT(worst_mm, 0.1);  // above the threshold for a correction
  EXPECT_LT(worst_mm, 0.2);
  EXPECT_GT(worst_yaw, 0.010);
  EXPECT_LT(worst_yaw, 0.025);
  EXPECT_LT(worst_yaw_still, 0.001);
}

}  // namespace
}  // namespace birdseye::pipeline
