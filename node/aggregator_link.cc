#include "node/aggregator_link.h"

#include <algorithm>

#include <zmq.hpp>

#include "core/util/config_error.h"
#include "core/wire/wire.h"
#include "core/util/clock.h"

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
    if (impl_->has_clock) clock_thread_ = std::thread([this] { ClockLoop(); });
  } catch (const zmq::error_t& e) {
    throw util::ConfigError(options.endpoint, "", std::string("cannot connect: ") + e.what());
  }
}

AggregatorLink::~AggregatorLink() {
  stop_ = true;
  if (clock_thread_.joinable()) clock_thread_.join();
}

void AggregatorLink::ClockLoop() {
  std::deque<std::pair<int64_t, int64_t>> samples;  // (rtt ns, offset ns), newest last
  uint64_t id = 0;
  while (!stop_) {
    const int64_t t1 = util::WallNs();
    wire::Ping p{options_.node_id, ++id, t1, 0, 0};
    try {
      (void)impl_->clock.send(zmq::buffer(wire::Encode(p)), zmq::send_flags::dontwait);
      zmq::pollitem_t item{impl_->clock.handle(), 0, ZMQ_POLLIN, 0};
      const int64_t deadline = t1 + static_cast<int64_t>(options_.ping_period_s * 1e9);
      while (!stop_ && util::WallNs() < deadline) {
        zmq::poll(&item, 1, std::chrono::milliseconds(50));
        if (!(item.revents & ZMQ_POLLIN)) continue;
        zmq::message_t reply;
        if (!impl_->clock.recv(reply, zmq::recv_flags::dontwait)) continue;
        const int64_t t4 = util::WallNs();
        std::string why;
        const auto r = wire::DecodePing(reply.to_string(), &why);
        if (!r || r->id != id) continue;  // late or foreign replies are ignored
        // NTP's estimate: offset = ((t2 - t1) + (t3 - t4)) / 2, delay = (t4 - t1) - (t3 - t2); the
        // sample with the least delay among the recent ones wins.
        samples.emplace_back((t4 - t1) - (r->t3_aggregator_ns - r->t2_aggregator_ns),
                             ((r->t2_aggregator_ns - t1) + (r->t3_aggregator_ns - t4)) / 2);
        if (samples.size() > 8) samples.pop_front();
        const auto best = *std::min_element(samples.begin(), samples.end());
        clock_rtt_us_ = best.first / 1000;
        clock_offset_ns_ = best.second;
        clock_known_ = true;
      }
    } catch (const zmq::error_t&) {
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
  }
}

void AggregatorLink::Enqueue(const char* topic, std::string payload) {
  if (queue_.size() >= options_.queue_limit) {
    queue_.pop_front();
    ++dropped_;
  }
  queue_.emplace_back(topic, std::move(payload));
}

void AggregatorLink::SendFrame(const messages::ZoneFrame& frame) { Enqueue(wire::kTopicFrame, wire::Encode(frame)); }

void AggregatorLink::SendStatus(const messages::NodeStatus& status) { Enqueue(wire::kTopicStatus, wire::Encode(status)); }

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
}

}  // namespace birdseye::node
