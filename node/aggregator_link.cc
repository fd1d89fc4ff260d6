#include "node/aggregator_link.h"

#include <algorithm>

#include <zmq.hpp>

#include "core/util/error.h"
#include "core/wire/wire.h"

namespace birdseye::node {

struct AggregatorLink::Impl {
  zmq::context_t context{1};
  zmq::socket_t push{context, zmq::socket_type::push};
  zmq::socket_t clock{context, zmq::socket_type::dealer};
  bool has_clock = false;
};

AggregatorLink::AggregatorLink(const LinkOptions& options) : options_(options), impl_(std::make_unique<Impl>()) {
  if (!options.Check()) throw util::ConfigError("--aggregator", "", "needs an endpoint and a node id");
  try {
    impl_->push.set(zmq::sockopt::sndhwm, 16);
    impl_->push.set(zmq::sockopt::linger, 0);
    impl_->push.set(zmq::sockopt::immediate, 1);  // no queueing on pipes that are not connected
    impl_->push.connect(options.endpoint);
    if (!options.clock_endpoint.empty()) {
      impl_->clock.set(zmq::sockopt::linger, 0);
      impl_->clock.set(zmq::sockopt::sndhwm, 4);
      impl_->clock.set(zmq::sockopt::immediate, 1);
      impl_->clock.connect(options.clock_endpoint);
      impl_->has_clock = true;
    }
  } catch (const zmq::error_t& e) {
    throw util::ConfigError(options.endpoint, "", std::string("cannot connect: ") + e.what());
  }
}

AggregatorLink::~AggregatorLink() = default;

void AggregatorLink::Enqueue(const char* topic, std::string payload) {
  if (queue_.size() >= options_.queue_limit) {
    queue_.pop_front();
    ++dropped_;
  }
  queue_.emplace_back(topic, std::move(payload));
}

void AggregatorLink::SendFrame(const world::ZoneFrame& frame) { Enqueue(wire::kTopicFrame, wire::Encode(frame)); }

void AggregatorLink::SendStatus(const world::NodeStatus& status) { Enqueue(wire::kTopicStatus, wire::Encode(status)); }

void AggregatorLink::Poll(int64_t now_ns) {
  while (!queue_.empty()) {
    const auto& [topic, payload] = queue_.front();
    try {
      if (!impl_->push.send(zmq::buffer(topic), zmq::send_flags::sndmore | zmq::send_flags::dontwait)) break;
      impl_->push.send(zmq::buffer(payload), zmq::send_flags::none);
    } catch (const zmq::error_t&) {
      break;
    }
    queue_.pop_front();
    ++sent_;
  }
  if (!impl_->has_clock) return;
  if ((now_ns - last_ping_ns_) * 1e-9 >= options_.ping_period_s) {
    last_ping_ns_ = now_ns;
    wire::Ping p{options_.node_id, ++ping_id_, now_ns, 0, 0};
    try {
      (void)impl_->clock.send(zmq::buffer(wire::Encode(p)), zmq::send_flags::dontwait);
    } catch (const zmq::error_t&) {
    }
  }
  zmq::message_t reply;
  while (true) {
    zmq::recv_result_t got;
    try {
      got = impl_->clock.recv(reply, zmq::recv_flags::dontwait);
    } catch (const zmq::error_t&) {
      break;
    }
    if (!got) break;
    std::string why;
    const auto p = wire::DecodePing(reply.to_string(), &why);
    if (!p || p->id != ping_id_) continue;  // late or foreign replies are ignored
    const int64_t t4 = std::chrono::duration_cast<std::chrono::nanoseconds>(
                           std::chrono::system_clock::now().time_since_epoch()).count();
    // NTP's estimate: offset = ((t2 - t1) + (t3 - t4)) / 2, delay = (t4 - t1) - (t3 - t2). A reply
    // read late inflates both, so the sample with the least delay among the recent ones wins.
    const int64_t offset = ((p->t2_aggregator_ns - p->t1_node_ns) + (p->t3_aggregator_ns - t4)) / 2;
    const double rtt_ms = ((t4 - p->t1_node_ns) - (p->t3_aggregator_ns - p->t2_aggregator_ns)) * 1e-6;
    samples_.emplace_back(rtt_ms, offset);
    if (samples_.size() > 8) samples_.pop_front();
    const auto best = std::min_element(samples_.begin(), samples_.end());
    clock_rtt_ms_ = best->first;
    clock_offset_ns_ = best->second;
    clock_known_ = true;
  }
}

}  // namespace birdseye::node
