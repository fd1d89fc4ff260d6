#include "viewer/aggregator_feed.h"

#include "core/wire/wire.h"

namespace birdseye::viewer {

AggregatorFeed::AggregatorFeed(zmq::context_t* context, const std::string& endpoint, const net::Curve& curve)
    : subscription_(context, endpoint, {wire::kTopicWorld, wire::kTopicEvent, wire::kTopicStatus, wire::kTopicBelief},
                    "--subscribe", curve) {}

void AggregatorFeed::Advance(double, Model* model) {
  subscription_.Drain(200, [model](const std::string& topic, const std::string& body, std::string* why) {
    if (topic == wire::kTopicWorld) {
      const auto w = wire::DecodeWorldState(body, why);
      if (w) model->Feed(*w);
      return w.has_value();
    }
    if (topic == wire::kTopicStatus) {
      const auto s = wire::DecodeNodeStatus(body, why);
      if (s) model->AddStatus(*s);
      return s.has_value();
    }
    if (topic == wire::kTopicBelief) {
      const auto b = wire::DecodeBelief(body, why);
      if (b) model->AddBelief(*b);
      return b.has_value();
    }
    const auto e = wire::DecodeEvent(body, why);
    if (e) model->AddEvent(*e);
    return e.has_value();
  });
}

}  // namespace birdseye::viewer
