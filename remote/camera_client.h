#pragma once
// The client side of a node's camera service (birdseye-node --serve tcp://*:5560): raw frames
// and the node's zone files on request (a REQ socket to the serve endpoint), and the low-rate
// preview stream (a SUB socket to the serve port + 1). Used by birdseye-calib (zone --node,
// capture --node) and the viewer's camera panel; knows no node code, only core/wire.
#include <cstdint>
#include <memory>
#include <optional>
#include <string>

#include <opencv2/core.hpp>

#include "core/messages/services.h"

namespace birdseye::remote {

// One raw frame from a node, decoded from its lossless PNG.
struct RemoteFrame {
  cv::Mat gray;              // 8-bit grey, the camera's full size
  uint64_t seq = 0;          // the node's frame sequence number
  int64_t t_capture_ns = 0;  // capture time, ns (the node's clock: wall time for live cameras)
  std::string node_id;       // the node that answered
};

// The zone and field files a node runs with, as text.
struct RemoteZone {
  std::string node_id, zone_yaml, field_yaml;
};

// One preview message and its image.
struct PreviewFrame {
  messages::Preview preview;  // as received (the JPEG bytes included)
  cv::Mat image;              // the decoded JPEG, 8-bit grey, preview size
};

struct CameraClientOptions {
  std::string endpoint;  // --node: the node's serve endpoint, tcp://HOST:PORT
  double timeout_s = 5;  // longest wait for one reply, s (0.1..600)
  // False with *why naming the option (--node, the timeout) and its accepted form or range.
  bool Check(std::string* why) const;
};

// Requests to one node's camera service. A REQ socket, re-created after a timeout (lazy pirate),
// so a lost reply or a restarted node never wedges it. Not thread-safe: one client per thread.
class CameraClient {
 public:
  // Connects (ZeroMQ connects lazily: the node may start later). Throws util::ConfigError
  // naming the endpoint when the options fail Check or ZeroMQ rejects the endpoint.
  explicit CameraClient(const CameraClientOptions& options);
  ~CameraClient();
  CameraClient(const CameraClient&) = delete;
  CameraClient& operator=(const CameraClient&) = delete;

  // The next frame the node takes with seq > after_seq (0: any; the node waits up to 3/4 of the timeout
  // for one; Grab returns within timeout_s in all). nullopt with *why (naming the endpoint) on a
  // timeout, an error reply, or a reply that does not decode to a frame of its stated size.
  std::optional<RemoteFrame> Grab(uint64_t after_seq, std::string* why);
  // The node's zone and field files. nullopt with *why as Grab, and when the node runs without
  // a zone (camera-only).
  std::optional<RemoteZone> Zone(std::string* why);

  const CameraClientOptions& options() const { return options_; }

 private:
  std::optional<messages::CameraReply> Request(const messages::CameraRequest& request, std::string* why);
  struct Impl;
  CameraClientOptions options_;
  std::unique_ptr<Impl> impl_;
};

// The preview stream of one node: a SUB socket connected to PreviewEndpoint(serve_endpoint),
// subscribed to wire::kTopicPreview. The node publishes only while someone subscribes, at most
// its --preview-fps. Not thread-safe.
class PreviewSubscriber {
 public:
  // Throws util::ConfigError naming the endpoint when it has no numeric port or ZeroMQ rejects it.
  explicit PreviewSubscriber(const std::string& serve_endpoint);
  ~PreviewSubscriber();
  PreviewSubscriber(const PreviewSubscriber&) = delete;
  PreviewSubscriber& operator=(const PreviewSubscriber&) = delete;

  // The next preview within timeout_ms (ms). nullopt on a timeout (*why says so) or a message
  // that does not decode (*why says why; the next call reads on).
  std::optional<PreviewFrame> Next(int timeout_ms, std::string* why);
  // Previews received and malformed messages dropped so far.
  uint64_t received() const { return received_; }
  uint64_t malformed() const { return malformed_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::string endpoint_;
  uint64_t received_ = 0, malformed_ = 0;
};

// The preview endpoint of a serve endpoint: its port + 1 ("tcp://h:5560" -> "tcp://h:5561",
// "tcp://*:5560" -> "tcp://*:5561"); "" when the endpoint is not tcp://HOST:PORT with a numeric
// port below 65535.
std::string PreviewEndpoint(const std::string& serve_endpoint);

}  // namespace birdseye::remote
