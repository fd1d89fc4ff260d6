#include "node/frame_message.h"

#include <gtest/gtest.h>

namespace birdseye::node {
namespace {

// A result with one robot whose every field has a distinct value.
pipeline::ZoneFrameResult Result() {
  pipeline::ZoneFrameResult r;
  r.seq = 41;
  r.t_capture_ns = 1'781'000'000'123'456'789;
  r.source = "frame_00041.png";
  r.known_tags = {1, 2, 3};
  r.unknown_tags = {99};
  r.detect_ms = 12.5;
  r.map_ms = 0.75;
  pipeline::RobotDetection d;
  d.tag = 17;
  d.robot = "r2";
  d.pose.x = 1.25;
  d.pose.y = -2.5;
  d.pose.yaw = 0.3;
  d.pose.cov_xy << 4e-6, 1e-6, 1e-6, 9e-6;
  d.pose.yaw_var = 2e-4;
  d.pose.height = 0.12;
  d.detection.decision_margin = 87.5f;
  d.detection.hamming = 1;
  // Raw libapriltag corners differ from the refined ones: the message carries the refined.
  d.detection.corners = {Eigen::Vector2d(0, 0), Eigen::Vector2d(1, 0), Eigen::Vector2d(1, 1), Eigen::Vector2d(0, 1)};
  d.corners.pixels = {Eigen::Vector2d(100.5, 200.25), Eigen::Vector2d(140, 200), Eigen::Vector2d(140, 240), Eigen::Vector2d(100, 240)};
  d.corners.refined = true;
  d.t_capture_ns = r.t_capture_ns + 17'250'000;  // its own instant, 17.25 ms into the frame
  r.robots = {d};
  return r;
}

TEST(FrameMessage, CarriesEveryFieldOfTheResult) {
  const messages::ZoneFrame f = FrameMessage(Result(), "zone4", 1280, 720);
  EXPECT_EQ(f.node_id, "zone4");
  EXPECT_EQ(f.seq, 41u);
  EXPECT_EQ(f.t_capture_ns, 1'781'000'000'123'456'789);
  EXPECT_EQ(f.t_sent_ns, 0);  // stamped by the sender
  EXPECT_EQ(f.image_width, 1280u);
  EXPECT_EQ(f.image_height, 720u);
  EXPECT_EQ(f.known_tags, (std::vector<int>{1, 2, 3}));
  EXPECT_EQ(f.detect_ms, 12.5);
  EXPECT_EQ(f.map_ms, 0.75);
  ASSERT_EQ(f.detections.size(), 1u);
  const messages::Detection& d = f.detections[0];
  EXPECT_EQ(d.tag, 17);
  EXPECT_EQ(d.robot, "r2");
  EXPECT_EQ(d.x, 1.25);
  EXPECT_EQ(d.y, -2.5);
  EXPECT_EQ(d.yaw, 0.3);
  EXPECT_EQ(d.cov_xy(1, 1), 9e-6);
  EXPECT_EQ(d.cov_xy(0, 1), 1e-6);
  EXPECT_EQ(d.yaw_var, 2e-4);
  EXPECT_EQ(d.tag_height, 0.12);
  EXPECT_EQ(d.decision_margin, 87.5f);
  EXPECT_EQ(d.hamming, 1);
  EXPECT_EQ(d.corners_px[0], Eigen::Vector2d(100.5, 200.25));
  EXPECT_EQ(d.corners_px[2], Eigen::Vector2d(140, 240));
  EXPECT_EQ(d.t_capture_ns, 1'781'000'000'140'706'789);
}

TEST(FrameMessage, AFrameWithoutRobotsIsStillAFrame) {
  pipeline::ZoneFrameResult r = Result();
  r.robots.clear();
  const messages::ZoneFrame f = FrameMessage(r, "zone4", 640, 480);
  EXPECT_TRUE(f.detections.empty());
  EXPECT_EQ(f.seq, 41u);
  EXPECT_EQ(f.known_tags.size(), 3u);
}

}  // namespace
}  // namespace birdseye::node
