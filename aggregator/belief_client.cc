#include "aggregator/belief_client.h"

#include <chrono>

#include <zmq.hpp>

#include "core/util/config_error.h"
#include "core/wire/wire.h"

namespace birdseye::aggregator {

bool BeliefSendOptions::Check(std::string* why) const {
  auto fail = [why](const std::string& reason) { return util::Reject(why, reason); };
  if (endpoint.empty()) return fail("--aggregator must name an endpoint (e.g. tcp://127.0.0.1:5555)");
  if (robot.empty()) return fail("--robot is required");
  if (trajectory.empty() && observations.empty()) return fail("--trajectory, --objects or both are required");
  if (!(speed > 0)) return fail("--speed must be > 0");
  if (queue_limit < 1) return fail("--queue-limit must be >= 1");
  return keys.Check(why);
}

struct BeliefSender::Impl {
  zmq::context_t context{1};
  zmq::socket_t socket{context, zmq::socket_type::push};
};

BeliefSender::BeliefSender(const std::string& endpoint, int queue_limit, const net::Curve& curve) : impl_(std::make_unique<Impl>()) {
  impl_->socket.set(zmq::sockopt::sndhwm, queue_limit);
  impl_->socket.set(zmq::sockopt::linger, 2000);
  net::Secure(&impl_->socket, net::SocketKind::kIngest, curve);
  try {
    impl_->socket.connect(endpoint);
  } catch (const zmq::error_t& e) {
    throw util::ConfigError(endpoint, "", std::string("cannot connect to the aggregator: ") + e.what());
  }
}

BeliefSender::~BeliefSender() = default;

bool BeliefSender::Send(const messages::Belief& belief, bool block) {
  if (!impl_->socket) {
    ++dropped_;
    return false;
  }
  const std::string bytes = wire::Encode(belief);
  const std::string topic = wire::kTopicBelief;
  const auto flags = block ? zmq::send_flags::none : zmq::send_flags::dontwait;
  if (!impl_->socket.send(zmq::buffer(topic), zmq::send_flags::sndmore | flags)) {
    ++dropped_;
    return false;
  }
  impl_->socket.send(zmq::buffer(bytes), flags);  // the parts of one message are queued together
  ++sent_;
  return true;
}

void BeliefSender::Flush(int timeout_ms) {
  if (!impl_->socket) return;
  // ZeroMQ has no "queue empty" query; linger on close does the waiting.
  impl_->socket.set(zmq::sockopt::linger, timeout_ms);
  impl_->socket.close();
}

}  // namespace birdseye::aggregator
