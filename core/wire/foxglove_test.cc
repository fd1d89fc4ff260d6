#include "core/wire/foxglove.h"

#include <cmath>

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include "proto/foxglove/FrameTransform.pb.h"
#include "proto/foxglove/PoseInFrame.pb.h"
#include "proto/foxglove/SceneUpdate.pb.h"

namespace birdseye::wire {
namespace {

constexpr double kTol = 1e-12;
constexpr int64_t kT = 1'700'000'000'123'456'789;

// The rotation a Foxglove quaternion stands for must turn polygon +x to the heading (cos yaw,
// sin yaw, 0) and keep +z: checked on the vectors, not against the encoder's formula, so a
// quaternion with w and z swapped or with the full yaw instead of its half fails.
void ExpectYaw(const foxglove::Quaternion& q, double yaw) {
  const Eigen::Quaterniond r(q.w(), q.x(), q.y(), q.z());
  EXPECT_NEAR(r.norm(), 1.0, kTol);
  const Eigen::Vector3d heading = r * Eigen::Vector3d::UnitX();
  EXPECT_NEAR(heading.x(), std::cos(yaw), kTol) << "yaw " << yaw;
  EXPECT_NEAR(heading.y(), std::sin(yaw), kTol) << "yaw " << yaw;
  EXPECT_NEAR(heading.z(), 0.0, kTol);
  EXPECT_NEAR((r * Eigen::Vector3d::UnitZ() - Eigen::Vector3d::UnitZ()).norm(), 0.0, kTol);
}

void ExpectTime(const google::protobuf::Timestamp& ts, int64_t seconds, int32_t nanos) {
  EXPECT_EQ(ts.seconds(), seconds);
  EXPECT_EQ(ts.nanos(), nanos);
}

messages::Track TrackAt(const std::string& robot, int tag, double x, double y, double yaw) {
  messages::Track t;
  t.robot = robot;
  t.tag = tag;
  t.x = x;
  t.y = y;
  t.yaw = yaw;
  return t;
}

TEST(Foxglove, PoseInFrameDecodesToTheTrackPoseInThePolygonFrame) {
  for (const double yaw : {0.0, 0.5, -2.0, 3.0, M_PI / 2}) {
    foxglove::PoseInFrame p;
    ASSERT_TRUE(p.ParseFromString(EncodePoseInFrame(TrackAt("r1", 100, 1.25, -0.5, yaw), kT)));
    ExpectTime(p.timestamp(), 1'700'000'000, 123'456'789);
    EXPECT_EQ(p.frame_id(), "polygon");
    EXPECT_EQ(p.pose().position().x(), 1.25);
    EXPECT_EQ(p.pose().position().y(), -0.5);
    EXPECT_EQ(p.pose().position().z(), 0.0);
    ExpectYaw(p.pose().orientation(), yaw);
  }
}

TEST(Foxglove, FrameTransformDecodesToPolygonFromRobot) {
  for (const double yaw : {0.3, -1.0, 2.5}) {
    foxglove::FrameTransform f;
    ASSERT_TRUE(f.ParseFromString(EncodeFrameTransform(TrackAt("r7", 107, 2.0, 3.5, yaw), kT)));
    ExpectTime(f.timestamp(), 1'700'000'000, 123'456'789);
    EXPECT_EQ(f.parent_frame_id(), "polygon");
    EXPECT_EQ(f.child_frame_id(), "r7");
    EXPECT_EQ(f.translation().x(), 2.0);
    EXPECT_EQ(f.translation().y(), 3.5);
    EXPECT_EQ(f.translation().z(), 0.0);
    ExpectYaw(f.rotation(), yaw);
  }
}

// google.protobuf.Timestamp wants nanos in [0, 1e9): times before 1970 round the seconds down.
TEST(Foxglove, TimestampsSplitIntoSecondsAndNanosRoundingDown) {
  const std::pair<int64_t, std::pair<int64_t, int32_t>> cases[] = {
      {0, {0, 0}}, {999'999'999, {0, 999'999'999}}, {1'000'000'000, {1, 0}}, {-1, {-1, 999'999'999}}, {-1'500'000'000, {-2, 500'000'000}}};
  for (const auto& [t_ns, expected] : cases) {
    foxglove::PoseInFrame p;
    ASSERT_TRUE(p.ParseFromString(EncodePoseInFrame(TrackAt("r1", 100, 0, 0, 0), t_ns)));
    ExpectTime(p.timestamp(), expected.first, expected.second);
  }
}

field::FieldLayout Layout() {
  field::FieldLayout f;
  f.width = 4;
  f.length = 3;
  // Lower-left corner (1, 2), 0.2 m, turned a quarter: its centre is (1 - 0.1, 2 + 0.1).
  f.floor_tags.push_back({0, 0.2, 1.0, 2.0, M_PI / 2});
  // Lower-left corner (0.5, 0.5), 0.1 m, upright: centre (0.55, 0.55).
  f.floor_tags.push_back({1, 0.1, 0.5, 0.5, 0});
  f.robots = {{"r1", 100, 0.1, 0.12, 0, 0.10}};
  return f;
}

TEST(Foxglove, SceneUpdateDecodesToTheMapAndOneEntityPerRobot) {
  messages::WorldState w;
  w.t_ns = kT;
  // r1 is in the layout; r9's tag is not, so it gets the default 0.08 m radius and 0.1 m height.
  w.tracks = {TrackAt("r1", 100, 1.5, 1.0, 0.3), TrackAt("r9", 999, 3.0, 2.0, -1.2)};
  foxglove::SceneUpdate u;
  ASSERT_TRUE(u.ParseFromString(EncodeSceneUpdate(Layout(), w)));
  EXPECT_EQ(u.deletions_size(), 0);
  ASSERT_EQ(u.entities_size(), 3);
  for (const auto& e : u.entities()) {
    EXPECT_EQ(e.frame_id(), "polygon") << e.id();
    ExpectTime(e.timestamp(), 1'700'000'000, 123'456'789);
  }

  const auto& map = u.entities(0);
  EXPECT_EQ(map.id(), "map");
  ASSERT_EQ(map.lines_size(), 1);
  EXPECT_EQ(map.lines(0).type(), foxglove::LinePrimitive::LINE_LOOP);
  ASSERT_EQ(map.lines(0).points_size(), 4);
  const double outline[4][2] = {{0, 0}, {4, 0}, {4, 3}, {0, 3}};
  for (int k = 0; k < 4; ++k) {
    EXPECT_EQ(map.lines(0).points(k).x(), outline[k][0]) << k;
    EXPECT_EQ(map.lines(0).points(k).y(), outline[k][1]) << k;
  }
  ASSERT_EQ(map.cubes_size(), 2);
  const double tags[2][4] = {{0.9, 2.1, 0.2, M_PI / 2}, {0.55, 0.55, 0.1, 0}};  // centre x, y, size, yaw
  for (int k = 0; k < 2; ++k) {
    const auto& c = map.cubes(k);
    EXPECT_NEAR(c.pose().position().x(), tags[k][0], kTol) << k;
    EXPECT_NEAR(c.pose().position().y(), tags[k][1], kTol) << k;
    EXPECT_GT(c.pose().position().z(), 0.0);  // just above the floor, so it is not hidden in it
    EXPECT_LT(c.pose().position().z(), 0.01);
    EXPECT_EQ(c.size().x(), tags[k][2]);
    EXPECT_EQ(c.size().y(), tags[k][2]);
    EXPECT_LT(c.size().z(), 0.01);  // flat
    ExpectYaw(c.pose().orientation(), tags[k][3]);
  }

  const struct {
    const char* id;
    const char* name;
    double x, y, yaw, radius, height;
  } robots[] = {{"robot/r1", "r1", 1.5, 1.0, 0.3, 0.10, 0.12}, {"robot/r9", "r9", 3.0, 2.0, -1.2, 0.08, 0.1}};
  for (int k = 0; k < 2; ++k) {
    const auto& e = u.entities(k + 1);
    const auto& r = robots[k];
    EXPECT_EQ(e.id(), r.id);
    ASSERT_EQ(e.cylinders_size(), 1) << r.id;
    const auto& c = e.cylinders(0);
    EXPECT_EQ(c.pose().position().x(), r.x);
    EXPECT_EQ(c.pose().position().y(), r.y);
    EXPECT_NEAR(c.pose().position().z(), r.height / 2, kTol);  // standing on the floor
    EXPECT_NEAR(c.size().x(), 2 * r.radius, kTol);
    EXPECT_NEAR(c.size().y(), 2 * r.radius, kTol);
    EXPECT_NEAR(c.size().z(), r.height, kTol);
    ExpectYaw(c.pose().orientation(), r.yaw);
    ASSERT_EQ(e.texts_size(), 1) << r.id;
    EXPECT_EQ(e.texts(0).text(), r.name);
    EXPECT_EQ(e.texts(0).pose().position().x(), r.x);
    EXPECT_EQ(e.texts(0).pose().position().y(), r.y);
    EXPECT_GT(e.texts(0).pose().position().z(), r.height);  // above the robot
    EXPECT_TRUE(e.texts(0).billboard());
  }
}

TEST(Foxglove, SceneUpdateOfALayoutWithoutSizeHasNoOutline) {
  field::FieldLayout layout = Layout();
  layout.width = 0;
  foxglove::SceneUpdate u;
  ASSERT_TRUE(u.ParseFromString(EncodeSceneUpdate(layout, messages::WorldState{})));
  ASSERT_EQ(u.entities_size(), 1);
  EXPECT_EQ(u.entities(0).lines_size(), 0);
  EXPECT_EQ(u.entities(0).cubes_size(), 2);
}

}  // namespace
}  // namespace birdseye::wire
