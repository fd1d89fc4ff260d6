#pragma once
// Live from the aggregator's PUB socket: world states, events, node statuses and robots'
// beliefs, as they arrive.
#include <string>

#include "viewer/feed.h"
#include "viewer/subscription.h"

namespace birdseye::viewer {

// Not thread-safe (see Feed).
class AggregatorFeed : public Feed {
 public:
  // Subscribes to birdseye/world, event, status and belief at endpoint (the aggregator's
  // --publish), in *context, with curve (keys off, or --secret-key and --aggregator-key). Throws
  // util::ConfigError naming --subscribe when it cannot connect.
  AggregatorFeed(zmq::context_t* context, const std::string& endpoint, const net::Curve& curve = {});
  // Feeds the model every message waiting (up to 200 a frame, so a flood cannot stall drawing).
  void Advance(double dt_s, Model* model) override;
  std::string Describe() const override { return subscription_.endpoint(); }
  bool recorded() const override { return true; }
  uint64_t malformed() const { return subscription_.malformed(); }

 private:
  Subscription subscription_;
};

}  // namespace birdseye::viewer
