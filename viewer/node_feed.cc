#include "viewer/node_feed.h"

#include "core/wire/wire.h"

namespace birdseye::viewer {

messages::WorldState WorldFromZoneFrame(const messages::ZoneFrame& f) {
  messages::WorldState w;
  w.t_ns = f.t_capture_ns;
  for (const auto& d : f.detections) {
    messages::Track tr;
    tr.robot = d.robot;
    tr.tag = d.tag;
    tr.x = d.x;
    tr.y = d.y;
    tr.yaw = d.yaw;
    tr.cov_xy = d.cov_xy;
    tr.yaw_var = d.yaw_var;
    tr.state = messages::TrackState::kConfirmed;
    tr.last_seen_ns = f.t_capture_ns;
    tr.zones = {f.node_id};
    w.tracks.push_back(tr);
  }
  messages::ZoneHealth z;
  z.node_id = f.node_id;
  z.last_frame_ns = f.t_capture_ns;
  z.frames = f.seq + 1;
  w.zones.push_back(z);
  return w;
}

NodeFeed::NodeFeed(zmq::context_t* context, const std::string& endpoint)
    : subscription_(context, endpoint, {wire::kTopicFrame}, "--node") {}

void NodeFeed::Advance(double, Model* model) {
  subscription_.Drain(200, [model](const std::string& topic, const std::string& body, std::string* why) {
    if (topic != wire::kTopicFrame) return true;
    const auto f = wire::DecodeZoneFrame(body, why);
    if (f) model->Feed(WorldFromZoneFrame(*f));
    return f.has_value();
  });
}

}  // namespace birdseye::viewer
