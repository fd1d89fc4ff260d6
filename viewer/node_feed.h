#pragma once
// Live from one node's PUB socket (birdseye-node --publish), no aggregator: each zone frame is
// shown as it is, every detection a track, no fusion.
#include <string>

#include "core/messages/messages.h"
#include "viewer/feed.h"
#include "viewer/subscription.h"

namespace birdseye::viewer {

// A zone frame as a world state of that one zone, at the frame's capture time (node clock):
// each detection one confirmed track seen now in the node's zone (pose and covariances as
// detected, no velocity), and the node's zone health (not stale, frames = seq + 1).
messages::WorldState WorldFromZoneFrame(const messages::ZoneFrame& frame);

// Not thread-safe (see Feed).
class NodeFeed : public Feed {
 public:
  // Subscribes to birdseye/frame at endpoint (the node's --publish), in *context. Throws
  // util::ConfigError naming --node when it cannot connect.
  NodeFeed(zmq::context_t* context, const std::string& endpoint);
  // Feeds the model every frame waiting (up to 200 a frame), through WorldFromZoneFrame.
  void Advance(double dt_s, Model* model) override;
  std::string Describe() const override { return subscription_.endpoint() + " (one node)"; }
  uint64_t malformed() const { return subscription_.malformed(); }

 private:
  Subscription subscription_;
};

}  // namespace birdseye::viewer
