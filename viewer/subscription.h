#pragma once
// A SUB socket for the live feeds: connected to one endpoint for some topics, drained without
// blocking, malformed messages counted and logged at a limited rate.
#include <functional>
#include <string>
#include <vector>

#include <zmq.hpp>

#include "core/util/rate_limiter.h"
#include "net/security.h"

namespace birdseye::viewer {

// Not thread-safe; owned by one feed.
class Subscription {
 public:
  // Decodes one message's body and feeds it on; false with *why when the body is malformed.
  using Handler = std::function<bool(const std::string& topic, const std::string& body, std::string* why)>;

  // Connects a SUB socket made in *context (which must outlive it) to endpoint for the topics.
  // Throws util::ConfigError naming `option` (as the user typed it) when it cannot connect.
  // curve: a CURVE client to a keyed aggregator (the viewer's key under viewers/), or off.
  Subscription(zmq::context_t* context, const std::string& endpoint, const std::vector<std::string>& topics,
               const std::string& option, const net::Curve& curve = {});
  // Hands up to max_messages waiting (topic, body) messages to handle; never blocks.
  void Drain(int max_messages, const Handler& handle);
  const std::string& endpoint() const { return endpoint_; }
  // Messages the handler rejected, and messages without a body, since construction.
  uint64_t malformed() const { return malformed_.count(); }

 private:
  zmq::socket_t socket_;
  std::string endpoint_;
  util::RateLimiter malformed_;
};

}  // namespace birdseye::viewer
