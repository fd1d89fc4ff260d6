#pragma once
// The node's camera service (birdseye-node --serve tcp://*:5560): the latest raw frame as a
// lossless PNG and the zone files on request (a ROUTER socket at the endpoint, which REQ clients
// talk to as to a REP socket but which never waits on one client), and a low-rate JPEG preview
// with the tags of its frame outlined, published on an XPUB socket at the port + 1 only while
// someone subscribes. Encoding, detection and sockets live on the server's own thread: the node
// loop only hands frames over with Offer, which never blocks and copies a frame only when a
// request or a due preview waits for one.
#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "core/messages/services.h"
#include "core/pipeline/zone_pipeline.h"
#include "core/vision/tag_detector.h"

namespace birdseye::node {

struct CameraServerOptions {
  std::string endpoint;        // --serve: ROUTER/REP endpoint, tcp://HOST:PORT (e.g. tcp://*:5560); the preview is at PORT + 1 ("": off)
  std::string node_id;         // the node's name in replies and previews
  double preview_fps = 2;      // --preview-fps: most previews a second, Hz (0 < fps <= 2)
  int preview_width = 640;     // --preview-width: preview image width, px (16..4096; never wider than the frame)
  int jpeg_quality = 80;       // preview JPEG quality (1..100)
  bool detect_without_result = true;   // frames offered without a result (camera-only): outline the tags of a due preview with a detector of our own
  vision::TagDetectorOptions detector;  // that detector (the node's --decimate, --threads, ...)

  // False with the first bad option (as typed on the command line) and its range in *why.
  bool Check(std::string* why = nullptr) const;
};

// The endpoint as others reach it: a wildcard host (`*`, `0.0.0.0`) replaced by `host`
// ("tcp://*:5560", "pi-zone3" -> "tcp://pi-zone3:5560"); other endpoints unchanged.
std::string AdvertisedEndpoint(const std::string& endpoint, const std::string& host);
// This machine's host name (gethostname), "localhost" when it has none.
std::string HostName();

// The tags of one frame as the preview outlines them: robots from result.robots, floor and
// landmark tags from result.known_detections; raw libapriltag corners, full-size pixels.
std::vector<messages::TagOutline> OutlinesOf(const pipeline::ZoneFrameResult& result);

// Counters of a server, readable from any thread.
struct CameraServerCounters {
  uint64_t frame_replies = 0;     // kFrame requests answered with a frame
  uint64_t zone_replies = 0;      // kZone requests answered
  uint64_t error_replies = 0;     // requests answered with an error (timeouts, no zone)
  uint64_t bad_requests = 0;      // requests that did not decode (answered with an error)
  uint64_t previews = 0;          // previews published
  uint64_t frames_copied = 0;     // frames Offer copied for a request or a preview
};

// Thread-safe: Offer and SetZone from any one thread (the node loop), the rest from any.
class CameraServer {
 public:
  // Binds both sockets and starts the server thread. Throws std::invalid_argument with Check's
  // reason, and util::ConfigError naming the endpoint and --serve when a socket cannot bind.
  explicit CameraServer(const CameraServerOptions& options);
  // Stops the thread; pending requests are not answered (their clients time out).
  ~CameraServer();
  CameraServer(const CameraServer&) = delete;
  CameraServer& operator=(const CameraServer&) = delete;

  // The node loop's one call per frame: records its seq, and copies the frame (and the result's
  // tag outlines; result may be null) only when a request or a due preview waits for a frame.
  // Never blocks on the server thread beyond a short lock, never encodes.
  void Offer(const pipeline::Frame& frame, const pipeline::ZoneFrameResult* result);
  // The zone and field files' text that kZone answers with ("" both: no zone, camera-only).
  void SetZone(std::string zone_yaml, std::string field_yaml);

  CameraServerCounters counters() const;
  // The bound endpoints, as given (the preview's is the port + 1).
  const std::string& endpoint() const { return options_.endpoint; }
  const std::string& preview_endpoint() const { return preview_endpoint_; }
  // Whether the preview socket has a subscriber now.
  bool previewing() const { return subscribed_.load(); }

 private:
  struct Snapshot {
    cv::Mat gray;  // a copy, owned
    uint64_t seq = 0;
    int64_t t_capture_ns = 0;
    bool has_result = false;
    std::vector<messages::TagOutline> tags;
  };
  struct Impl;
  void Loop();
  CameraServerOptions options_;
  std::string preview_endpoint_;
  std::unique_ptr<Impl> impl_;
  // Set by the server thread when it waits for a frame; cleared by Offer once it copied one.
  std::atomic<bool> wanted_{false};
  std::atomic<bool> subscribed_{false};
  std::atomic<bool> stop_{false};
  mutable std::mutex mutex_;  // guards snapshot_, fresh_, zone_, counters_
  Snapshot snapshot_;
  bool fresh_ = false;  // snapshot_ not yet taken by the server thread
  std::string zone_yaml_, field_yaml_;
  CameraServerCounters counters_;
  std::thread thread_;
};

// A node's server: `options` with node_id and detector already set; kZone answers with the text
// of the two files ("" both: camera-only, no zone). Logs where it serves. Throws as the
// constructor, and util::ConfigError naming a file that cannot be read.
std::unique_ptr<CameraServer> StartCameraServer(const CameraServerOptions& options, const std::string& zone_path,
                                                const std::string& field_path);

}  // namespace birdseye::node
