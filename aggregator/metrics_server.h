#pragma once
// A small HTTP server (civetweb) for Prometheus scrapes: GET /metrics answers 200 with the text
// a render callback returns (Content-Type: text/plain; version=0.0.4; charset=utf-8); any other
// path is 404, any other method on /metrics 405. It runs its own threads; the callback is called
// on them, so it must be thread-safe (the aggregator's reads a MetricsBoard, aggregator/metrics.h).
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "aggregator/metrics.h"

struct mg_context;
struct mg_connection;

namespace birdseye::aggregator {

// Where the metrics are served: host ("" = every IPv4 interface; an IPv6 address without its
// brackets when ipv6, "::" = every IPv6 interface) and TCP port (0 = a free one).
struct MetricsEndpoint {
  std::string host;
  int port = 0;
  bool ipv6 = false;
  bool operator==(const MetricsEndpoint&) const = default;
};

// Parses --metrics: "tcp://*:9109", "tcp://127.0.0.1:9109", "tcp://[::]:9109", "tcp://[::1]:9109",
// ":9109" or "9109" (port 0..65535; "*" and an empty host mean every IPv4 interface, "[::]"
// every IPv6 one). nullopt with *why naming --metrics and the accepted forms otherwise.
std::optional<MetricsEndpoint> ParseMetricsEndpoint(const std::string& text, std::string* why);

struct MetricsServerOptions {
  std::string listen = "tcp://*:9109";  // bind address, as ParseMetricsEndpoint takes it
  int threads = 2;                      // civetweb worker threads, 1..16
  // False with *why naming --metrics (or the thread count) and the accepted values.
  bool Check(std::string* why) const;
};

class MetricsServer {
 public:
  // The body of a 200 answer; called on the server's threads.
  using Render = std::function<std::string()>;

  // Binds and starts serving; nullptr with *why (naming the address) when the options fail
  // Check or the address cannot be bound.
  static std::unique_ptr<MetricsServer> Start(const MetricsServerOptions& options, Render render, std::string* why);
  // Stops the server: waits for the requests being answered. Takes milliseconds, not civetweb's
  // 2 s listening poll: a connection to the port wakes that poll.
  ~MetricsServer();
  MetricsServer(const MetricsServer&) = delete;
  MetricsServer& operator=(const MetricsServer&) = delete;

  // The TCP port bound (the free one picked for port 0).
  int port() const { return port_; }

 private:
  explicit MetricsServer(Render render) : render_(std::move(render)) {}
  static int Handle(mg_connection* connection, void* self);

  Render render_;
  mg_context* context_ = nullptr;
  int port_ = 0;
  std::string wake_host_;  // a local address of the listening socket, for the stop's wake-up connection
  bool wake_ipv6_ = false;
};

// A recorder's output measured on disk, for RecordingCounters: each segment counted once, at its
// final size once the next one opens, the open one at its current size (a segment deleted by
// retention keeps the size last seen). Reads file sizes; not thread-safe (the main loop's).
class RecordingTally {
 public:
  // The counters for a recorder whose segments (oldest first, the open one last) and message
  // count are these.
  RecordingCounters Update(const std::vector<std::string>& segments, uint64_t messages);

 private:
  std::string open_path_;       // the newest segment seen
  uint64_t open_bytes_ = 0;     // its size when last read, B
  uint64_t closed_bytes_ = 0;   // the older segments' final sizes, B
  uint64_t segments_ = 0;       // distinct segments seen
};

}  // namespace birdseye::aggregator
