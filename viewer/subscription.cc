#include "viewer/subscription.h"

#include "core/util/clock.h"
#include "core/util/config_error.h"
#include "core/util/logging.h"

namespace birdseye::viewer {

Subscription::Subscription(zmq::context_t* context, const std::string& endpoint, const std::vector<std::string>& topics,
                           const std::string& option, const net::Curve& curve)
    : socket_(*context, zmq::socket_type::sub), endpoint_(endpoint) {
  socket_.set(zmq::sockopt::linger, 0);
  net::Secure(&socket_, net::SocketKind::kWorld, curve);
  for (const auto& t : topics) socket_.set(zmq::sockopt::subscribe, t);
  try {
    socket_.connect(endpoint);
  } catch (const zmq::error_t& e) {
    throw util::ConfigError(endpoint, "", option + ": cannot connect: " + e.what());
  }
}

void Subscription::Drain(int max_messages, const Handler& handle) {
  for (int k = 0; k < max_messages; ++k) {
    zmq::message_t topic, body;
    if (!socket_.recv(topic, zmq::recv_flags::dontwait)) break;
    std::string why;
    const std::string t = topic.to_string();
    bool ok = topic.more() && socket_.recv(body, zmq::recv_flags::dontwait);
    if (!ok) {
      why = "no body after the topic";
    } else {
      ok = handle(t, body.to_string(), &why);
    }
    if (!ok && malformed_.Allow(util::MonotonicNs())) {
      BE_LOG_WARN("birdseye-viewer: {}: malformed {} message ({} so far): {}", endpoint_, t, malformed_.count(), why);
    }
  }
}

}  // namespace birdseye::viewer
