#include "node/frame_message.h"

namespace birdseye::node {

messages::ZoneFrame FrameMessage(const pipeline::ZoneFrameResult& r, const std::string& node_id, uint32_t width, uint32_t height) {
  messages::ZoneFrame f;
  f.node_id = node_id;
  f.seq = r.seq;
  f.t_capture_ns = r.t_capture_ns;
  f.image_width = width;
  f.image_height = height;
  f.known_tags = r.known_tags;
  f.detect_ms = r.detect_ms;
  f.map_ms = r.map_ms;
  for (const auto& d : r.robots) {
    messages::Detection o;
    o.tag = d.tag;
    o.robot = d.robot;
    o.corners_px = d.corners.pixels;
    o.decision_margin = d.detection.decision_margin;
    o.hamming = d.detection.hamming;
    o.x = d.pose.x;
    o.y = d.pose.y;
    o.yaw = d.pose.yaw;
    o.cov_xy = d.pose.cov_xy;
    o.yaw_var = d.pose.yaw_var;
    o.tag_height = d.pose.height;
    o.t_capture_ns = d.t_capture_ns;
    f.detections.push_back(o);
  }
  return f;
}

}  // namespace birdseye::node
