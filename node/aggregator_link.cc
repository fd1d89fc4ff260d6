#include "node/aggregator_link.h"

#include <algorithm>
#include <chrono>
#include <stdexcept>

#include <zmq.hpp>

#include "core/util/clock.h"
#include "core/util/config_error.h"
#include "core/util/logging.h"
#include "core/wire/wire.h"

namespace birdseye::node {

bool LinkOptions::Check(std::string* why) const {
  auto fail = [why](const std::string& reason) { return util::Reject(why, reason); };
  if (endpoint.empty()) return fail("--aggregator: expected an endpoint such as tcp://HOST:PORT, got none");
  if (node_id.empty()) return fail("--node-id: expected a name, got none");
  if (queue_limit < 1 || queue_limit > 100000) {
    return fail("--queue-limit: expected 1..100000 messages, got " + std::to_string(queue_limit));
  }
  if (!(ping_period_s >= 0.01 && ping_period_s <= 60)) {
    return fail("--ping-period: expected 0.01..60 s, got " + fmt::format("{}", ping_period_s));
  }
  return clock.Check(why);
}

struct AggregatorLink::Impl {
  zmq::context_t context{1};
  zmq::socket_t push{context, zmq::socket_type::push};
  zmq::socket_t clock{context, zmq::socket_type::dealer};
  bool has_clock = false;
};

AggregatorLink::AggregatorLink(const LinkOptions& options) : options_(options), impl_(std::make_unique<Impl>()) {
  std::string why;
  if (!options.Check(&why)) throw std::invalid_argument(why);
  std::string current = options.endpoint, flag = "--aggregator";
  try {
    impl_->push.set(zmq::sockopt::sndhwm, 16);
    impl_->push.set(zmq::sockopt::linger, 0);
    impl_->push.set(zmq::sockopt::immediate, 1);  // no queueing on pipes that are not connected
    net::Secure(&impl_->push, net::SocketKind::kIngest, options.curve);
    impl_->push.connect(options.endpoint);
    if (!options.clock_endpoint.empty()) {
      current = options.clock_endpoint;
      flag = "--clock-endpoint";
      impl_->clock.set(zmq::sockopt::linger, 0);
      impl_->clock.set(zmq::sockopt::sndhwm, 4);
      impl_->clock.set(zmq::sockopt::immediate, 1);
      net::Secure(&impl_->clock, net::SocketKind::kClock, options.curve);
      impl_->clock.connect(options.clock_endpoint);
      impl_->has_clock = true;
    }
  } catch (const zmq::error_t& e) {
    throw util::ConfigError(current, "", flag + ": cannot connect: " + e.what());
  }
  if (impl_->has_clock) clock_thread_ = std::thread([this] { ClockLoop(); });
}

AggregatorLink::~AggregatorLink() {
  stop_ = true;
  if (clock_thread_.joinable()) clock_thread_.join();
}

void AggregatorLink::ClockLoop() {
  ClockEstimator estimator(options_.clock);
  uint64_t id = 0;
  // Pings sent and not yet answered (id, t1), newest last: a reply may come after the next ping
  // went out (round trips longer than --ping-period), and still counts.
  std::deque<std::pair<uint64_t, int64_t>> pending;
  constexpr size_t kPendingLimit = 32;
  while (!stop_) {
    const int64_t t1 = util::WallNs();
    wire::Ping p{options_.node_id, ++id, t1, 0, 0};
    pending.emplace_back(id, t1);
    if (pending.size() > kPendingLimit) pending.pop_front();
    try {
      (void)impl_->clock.send(zmq::buffer(wire::Encode(p)), zmq::send_flags::dontwait);
      zmq::pollitem_t item{impl_->clock.handle(), 0, ZMQ_POLLIN, 0};
      const int64_t deadline = t1 + static_cast<int64_t>(options_.ping_period_s * 1e9);
      while (!stop_ && util::WallNs() < deadline) {
        const int64_t left_ms = (deadline - util::WallNs()) / 1'000'000;
        zmq::poll(&item, 1, std::chrono::milliseconds(std::clamp<int64_t>(left_ms, 1, 50)));
        if (!(item.revents & ZMQ_POLLIN)) continue;
        zmq::message_t reply;
        if (!impl_->clock.recv(reply, zmq::recv_flags::dontwait)) continue;
        const int64_t t4 = util::WallNs();
        std::string why;
        const auto r = wire::DecodePing(reply.to_string(), &why);
        if (!r) continue;
        const auto sent = std::find_if(pending.begin(), pending.end(), [&](const auto& q) { return q.first == r->id; });
        if (sent == pending.end()) continue;  // answered already, too old, or foreign
        const int64_t sent_t1 = sent->second;
        pending.erase(sent);
        if (!estimator.Add(sent_t1, r->t2_aggregator_ns, r->t3_aggregator_ns, t4)) continue;
        clock_rtt_ns_ = estimator.delay_ns();
        clock_jitter_ns_ = estimator.jitter_ns();
        clock_offset_ns_ = estimator.offset_ns();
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

void AggregatorLink::Poll(int64_t /*now_ns*/) {
  while (!queue_.empty()) {
    const auto& [topic, payload] = queue_.front();
    try {
      if (!impl_->push.send(zmq::buffer(topic), zmq::send_flags::sndmore | zmq::send_flags::dontwait)) break;
      // The rest of a multipart message is always taken once its first part was.
      impl_->push.send(zmq::buffer(payload), zmq::send_flags::none);
    } catch (const zmq::error_t&) {
      break;
    }
    queue_.pop_front();
    ++sent_;
  }
}

}  // namespace birdseye::node
