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
#include "net/security.h"
#include "node/clock_estimator.h"

namespace birdseye::node {

struct LinkOptions {
  std::string endpoint;        // --aggregator: aggregator ingest, e.g. tcp://127.0.0.1:5555
  std::string clock_endpoint;  // --clock-endpoint: aggregator clock ROUTER, e.g. tcp://127.0.0.1:5557 ("": none)
  std::string node_id;         // --node-id: the node's name on the wire
  size_t queue_limit = 64;     // --queue-limit: messages waiting before the oldest is dropped (1..100000)
  double ping_period_s = 0.05;   // --ping-period: seconds between clock pings (0.01..60; --clock-window of them kept)
  ClockEstimatorOptions clock; // the clock estimate over the pings
  net::Curve curve;            // --secret-key, --aggregator-key: CURVE client on both sockets (off: plain)

  // False with the option (as typed on the command line) and its accepted range in *why.
  bool Check(std::string* why = nullptr) const;
};

// Not thread-safe: used from the node's loop (the clock figures may be read from any thread).
class AggregatorLink {
 public:
  // Throws std::invalid_argument with Check()'s reason when the options fail it, and
  // util::ConfigError naming the endpoint and its option when ZeroMQ rejects it.
  explicit AggregatorLink(const LinkOptions& options);
  ~AggregatorLink();

  // Queue one message; the oldest queued one is dropped (and counted) when the queue is full.
  void SendFrame(const messages::ZoneFrame& frame);
  void SendStatus(const messages::NodeStatus& status);
  // Moves queued messages to the socket as far as it takes them without waiting. now_ns: the
  // node's wall clock.
  void Poll(int64_t now_ns);

  // Messages dropped from the queue, and handed to ZeroMQ, so far.
  uint64_t dropped() const { return dropped_; }
  uint64_t sent() const { return sent_; }
  size_t queued() const { return queue_.size(); }
  // Clock offset (aggregator minus node), measured by a thread of its own that pings once per
  // ping_period_s and polls for the replies, so their arrival time is exact (ClockEstimator).
  int64_t clock_offset_ns() const { return clock_offset_ns_.load(); }
  // The least round-trip delay of the estimator's window, ms: the offset's error is at most this.
  double clock_rtt_ms() const { return clock_rtt_ns_.load() * 1e-6; }
  // RMS of recent offsets about the estimate, ms.
  double clock_jitter_ms() const { return clock_jitter_ns_.load() * 1e-6; }
  bool clock_known() const { return clock_known_.load(); }

 private:
  void Enqueue(const char* topic, std::string payload);
  void ClockLoop();
  struct Impl;
  LinkOptions options_;
  std::unique_ptr<Impl> impl_;
  std::deque<std::pair<std::string, std::string>> queue_;
  uint64_t dropped_ = 0, sent_ = 0;
  std::atomic<int64_t> clock_offset_ns_{0}, clock_rtt_ns_{0}, clock_jitter_ns_{0};
  std::atomic<bool> clock_known_{false}, stop_{false};
  std::thread clock_thread_;
};

}  // namespace birdseye::node
