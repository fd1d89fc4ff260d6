#pragma once
// A node's link to the aggregator over ZeroMQ: zone frames and status go out on a PUSH socket
// (connected, so the aggregator may start later or restart; ZeroMQ reconnects), clock pings on a
// DEALER socket. Nothing here ever blocks the pipeline: messages wait in a bounded queue, the
// oldest is dropped and counted when the aggregator is slow or absent.
#include <atomic>
#include <cstdint>
#include <deque>
#include <memory>
#include <string>
#include <thread>

#include "core/messages/messages.h"

namespace birdseye::node {

struct LinkOptions {
  std::string endpoint;        // aggregator ingest, e.g. tcp://127.0.0.1:5555
  std::string clock_endpoint;  // aggregator clock ROUTER, e.g. tcp://127.0.0.1:5557 ("": none)
  std::string node_id;
  size_t queue_limit = 64;     // messages waiting before the oldest is dropped
  double ping_period_s = 1.0;
  bool Check() const { return !endpoint.empty() && !node_id.empty() && queue_limit > 0 && ping_period_s > 0; }
};

// Not thread-safe: used from the node's loop.
class AggregatorLink {
 public:
  // Throws util::ConfigError naming the endpoint when it is malformed.
  explicit AggregatorLink(const LinkOptions& options);
  ~AggregatorLink();

  void SendFrame(const messages::ZoneFrame& frame);
  void SendStatus(const messages::NodeStatus& status);
  // Moves queued messages to the socket. now_ns: the node's wall clock.
  void Poll(int64_t now_ns);

  uint64_t dropped() const { return dropped_; }
  uint64_t sent() const { return sent_; }
  // Clock offset (aggregator minus node), measured by a thread of its own that pings once per
  // ping_period_s and waits for the reply, so the reply's arrival time is exact.
  int64_t clock_offset_ns() const { return clock_offset_ns_.load(); }
  double clock_rtt_ms() const { return clock_rtt_us_.load() * 1e-3; }
  bool clock_known() const { return clock_known_.load(); }

 private:
  void Enqueue(const char* topic, std::string payload);
  struct Impl;
  LinkOptions options_;
  std::unique_ptr<Impl> impl_;
  std::deque<std::pair<std::string, std::string>> queue_;
  void ClockLoop();
  uint64_t dropped_ = 0, sent_ = 0;
  std::atomic<int64_t> clock_offset_ns_{0}, clock_rtt_us_{0};
  std::atomic<bool> clock_known_{false}, stop_{false};
  std::thread clock_thread_;
};

}  // namespace birdseye::node
