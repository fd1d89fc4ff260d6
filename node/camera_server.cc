#include "node/camera_server.h"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <deque>
#include <fstream>
#include <map>
#include <optional>
#include <sstream>
#include <stdexcept>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <zmq.hpp>

#include "core/util/clock.h"
#include "core/util/config_error.h"
#include "core/util/logging.h"
#include "core/util/rate_limiter.h"
#include "core/wire/wire.h"
#include "net/security.h"
#include "remote/camera_client.h"

namespace birdseye::node {
namespace {

constexpr size_t kMaxPending = 64;          // frame requests waiting at once; more are refused
constexpr uint32_t kDefaultWaitMs = 1000;   // a request's wait when it gives none
constexpr uint32_t kMaxWaitMs = 60'000;     // the longest wait a request may ask for

messages::TagOutline Outline(const vision::TagDetection& d, bool robot) {
  messages::TagOutline t;
  t.tag = d.id;
  t.robot = robot;
  t.corners_px.reserve(8);
  for (const auto& c : d.corners) {
    t.corners_px.push_back(c.x());
    t.corners_px.push_back(c.y());
  }
  return t;
}

// All parts of one message.
std::vector<zmq::message_t> ReceiveAll(zmq::socket_t& socket) {
  std::vector<zmq::message_t> parts;
  zmq::message_t part;
  do {
    if (!socket.recv(part, zmq::recv_flags::dontwait)) break;
    parts.push_back(std::move(part));
  } while (socket.get(zmq::sockopt::rcvmore));
  return parts;
}

}  // namespace

bool CameraServerOptions::Check(std::string* why) const {
  if (!endpoint.empty() && remote::PreviewEndpoint(endpoint).empty()) {
    return util::Reject(why, "--serve: expected tcp://HOST:PORT with a port below 65535 (the preview takes PORT + 1), e.g. "
                             "tcp://*:5560, got '" + endpoint + "'");
  }
  if (!(preview_fps > 0 && preview_fps <= 2)) {
    return util::Reject(why, "--preview-fps: expected a rate within (0, 2] Hz, got " + util::FormatNumber(preview_fps));
  }
  if (preview_width < 16 || preview_width > 4096) {
    return util::Reject(why, "--preview-width: expected 16..4096 px, got " + std::to_string(preview_width));
  }
  if (jpeg_quality < 1 || jpeg_quality > 100) {
    return util::Reject(why, "preview JPEG quality: expected 1..100, got " + std::to_string(jpeg_quality));
  }
  return detector.Check(why);
}

std::string AdvertisedEndpoint(const std::string& endpoint, const std::string& host) {
  for (const std::string wildcard : {"tcp://*:", "tcp://0.0.0.0:"}) {
    if (endpoint.rfind(wildcard, 0) == 0) return "tcp://" + host + ":" + endpoint.substr(wildcard.size());
  }
  return endpoint;
}

std::string HostName() {
  char name[256] = {};
  if (gethostname(name, sizeof(name) - 1) != 0 || name[0] == '\0') return "localhost";
  return name;
}

std::vector<messages::TagOutline> OutlinesOf(const pipeline::ZoneFrameResult& result) {
  std::vector<messages::TagOutline> tags;
  tags.reserve(result.robots.size() + result.known_detections.size());
  for (const auto& r : result.robots) tags.push_back(Outline(r.detection, true));
  for (const auto& d : result.known_detections) tags.push_back(Outline(d, false));
  return tags;
}

struct CameraServer::Impl {
  zmq::context_t context{1};
  zmq::socket_t router{context, zmq::socket_type::router};
  zmq::socket_t xpub{context, zmq::socket_type::xpub};
  struct Pending {
    std::vector<zmq::message_t> envelope;  // the client's routing parts, delimiter included
    uint64_t after_seq = 0;
    int64_t deadline_ns = 0;
  };
  std::deque<Pending> pending;
  std::map<std::string, bool> topics;  // subscribed topics (XPUB passes each one once)
  std::optional<vision::TagDetector> detector;
  util::RateLimiter bad_log{10'000'000'000};
};

CameraServer::CameraServer(const CameraServerOptions& options)
    : options_(options), preview_endpoint_(remote::PreviewEndpoint(options.endpoint)), impl_(std::make_unique<Impl>()) {
  std::string why;
  if (!options.Check(&why)) throw std::invalid_argument(why);
  if (options.endpoint.empty()) throw std::invalid_argument("--serve: expected tcp://HOST:PORT, got none");
  auto bind = [](zmq::socket_t& socket, const std::string& endpoint, const std::string& what) {
    socket.set(zmq::sockopt::linger, 0);
    socket.set(zmq::sockopt::sndhwm, 4);
    net::Secure(&socket, net::SocketKind::kRequest);  // requests and subscriptions only
    try {
      socket.bind(endpoint);
    } catch (const zmq::error_t& e) {
      throw util::ConfigError(endpoint, "", "--serve: cannot bind the " + what + " socket: " + e.what());
    }
  };
  bind(impl_->router, options.endpoint, "camera");
  bind(impl_->xpub, preview_endpoint_, "preview");
  thread_ = std::thread([this] { Loop(); });
}

CameraServer::~CameraServer() {
  stop_ = true;
  if (thread_.joinable()) thread_.join();
}

void CameraServer::Offer(const pipeline::Frame& frame, const pipeline::ZoneFrameResult* result) {
  if (!wanted_.load(std::memory_order_acquire)) return;
  // Copied, so that a source reusing its buffer for the next frame never tears an encode.
  Snapshot s;
  s.gray = frame.gray.clone();
  s.seq = frame.seq;
  s.t_capture_ns = frame.t_capture_ns;
  s.has_result = result != nullptr;
  if (result) s.tags = OutlinesOf(*result);
  std::lock_guard<std::mutex> lock(mutex_);
  snapshot_ = std::move(s);
  fresh_ = true;
  ++counters_.frames_copied;
  wanted_.store(false, std::memory_order_release);
}

void CameraServer::SetZone(std::string zone_yaml, std::string field_yaml) {
  std::lock_guard<std::mutex> lock(mutex_);
  zone_yaml_ = std::move(zone_yaml);
  field_yaml_ = std::move(field_yaml);
}

CameraServerCounters CameraServer::counters() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return counters_;
}

void CameraServer::Loop() {
  Impl& im = *impl_;
  const int64_t preview_period_ns = static_cast<int64_t>(1e9 / options_.preview_fps);
  int64_t preview_due_ns = 0;
  auto count = [this](uint64_t CameraServerCounters::*field) {
    std::lock_guard<std::mutex> lock(mutex_);
    ++(counters_.*field);
  };
  // Replies to one client: its envelope, then the reply.
  auto reply = [&](std::vector<zmq::message_t>& envelope, const messages::CameraReply& r) {
    for (auto& part : envelope) im.router.send(part, zmq::send_flags::sndmore | zmq::send_flags::dontwait);
    const std::string bytes = wire::Encode(r);
    im.router.send(zmq::buffer(bytes), zmq::send_flags::dontwait);
  };
  auto error_reply = [&](std::vector<zmq::message_t>& envelope, const std::string& error) {
    messages::CameraReply r;
    r.node_id = options_.node_id;
    r.error = error;
    reply(envelope, r);
  };
  auto handle_request = [&](std::vector<zmq::message_t> parts) {
    // ROUTER parts: the client's identity, (for REQ clients) an empty delimiter, the request.
    std::vector<zmq::message_t> envelope;
    size_t i = 0;
    if (!parts.empty()) envelope.push_back(std::move(parts[i++]));
    bool delimited = false;
    while (i < parts.size() && !delimited) {
      delimited = parts[i].size() == 0;
      envelope.push_back(std::move(parts[i++]));
    }
    if (!delimited) envelope.emplace_back();  // a peer that sent none gets one, harmlessly
    const size_t body = parts.size() - i;
    std::string why;
    std::optional<messages::CameraRequest> request;
    if (body != 1) {
      why = std::to_string(body) + " request parts, expected 1";
    } else {
      request = wire::DecodeCameraRequest(parts[i].to_string(), &why);
    }
    if (!request) {
      count(&CameraServerCounters::bad_requests);
      if (im.bad_log.Allow(util::MonotonicNs())) {
        BE_LOG_WARN("--serve {}: malformed request ({}); answered with an error ({} so far)", options_.endpoint, why,
                    im.bad_log.count());
      }
      error_reply(envelope, "malformed request: " + why);
      return;
    }
    if (request->what == messages::CameraRequest::What::kZone) {
      messages::CameraReply r;
      r.node_id = options_.node_id;
      {
        std::lock_guard<std::mutex> lock(mutex_);
        r.zone_yaml = zone_yaml_;
        r.field_yaml = field_yaml_;
      }
      if (r.zone_yaml.empty()) {
        r.error = "node " + options_.node_id + " runs camera-only (no --zone/--field yet): no zone to send";
        count(&CameraServerCounters::error_replies);
      } else {
        count(&CameraServerCounters::zone_replies);
      }
      reply(envelope, r);
      return;
    }
    if (im.pending.size() >= kMaxPending) {
      count(&CameraServerCounters::error_replies);
      error_reply(envelope, "busy: " + std::to_string(kMaxPending) + " frame requests already wait");
      return;
    }
    const uint32_t wait_ms = request->timeout_ms == 0 ? kDefaultWaitMs : std::min(request->timeout_ms, kMaxWaitMs);
    im.pending.push_back({std::move(envelope), request->after_seq, util::MonotonicNs() + int64_t{wait_ms} * 1'000'000});
  };
  auto handle_subscription = [&](const zmq::message_t& m) {
    if (m.size() == 0) return;
    const auto* data = static_cast<const char*>(m.data());
    const std::string topic(data + 1, m.size() - 1);
    if (data[0] == 1) {
      im.topics[topic] = true;
    } else if (data[0] == 0) {
      im.topics.erase(topic);
    }
    bool any = false;
    for (const auto& [t, on] : im.topics) any = any || (on && std::string(wire::kTopicPreview).rfind(t, 0) == 0);
    if (any != subscribed_.load()) {
      BE_LOG_INFO("preview {}: {}", preview_endpoint_, any ? "subscribed, publishing" : "no subscriber left, stopped");
    }
    subscribed_ = any;
  };
  auto publish_preview = [&](const Snapshot& s) {
    messages::Preview p;
    p.node_id = options_.node_id;
    p.seq = s.seq;
    p.t_capture_ns = s.t_capture_ns;
    p.image_width = s.gray.cols;
    p.image_height = s.gray.rows;
    if (s.has_result) {
      p.tags = s.tags;
    } else if (options_.detect_without_result) {
      if (!im.detector) im.detector.emplace(options_.detector);
      for (const auto& d : im.detector->Detect(s.gray)) p.tags.push_back(Outline(d, false));
    }
    cv::Mat small = s.gray;
    const int width = std::min(options_.preview_width, s.gray.cols);
    if (width != s.gray.cols) {
      const int height = std::max(1, static_cast<int>(std::lround(s.gray.rows * static_cast<double>(width) / s.gray.cols)));
      cv::resize(s.gray, small, cv::Size(width, height), 0, 0, cv::INTER_AREA);
    }
    std::vector<uchar> jpeg;
    cv::imencode(".jpg", small, jpeg, {cv::IMWRITE_JPEG_QUALITY, options_.jpeg_quality});
    p.jpeg.assign(jpeg.begin(), jpeg.end());
    const std::string bytes = wire::Encode(p);
    im.xpub.send(zmq::buffer(std::string(wire::kTopicPreview)), zmq::send_flags::sndmore | zmq::send_flags::dontwait);
    count(&CameraServerCounters::previews);
    im.xpub.send(zmq::buffer(bytes), zmq::send_flags::dontwait);
  };

  while (!stop_) {
    // Frames arrive through Offer, not a socket: poll briefly while one is wanted.
    const bool waiting = wanted_.load();
    zmq::pollitem_t items[] = {{im.router.handle(), 0, ZMQ_POLLIN, 0}, {im.xpub.handle(), 0, ZMQ_POLLIN, 0}};
    zmq::poll(items, 2, std::chrono::milliseconds(waiting ? 2 : 50));
    if (items[0].revents & ZMQ_POLLIN) {
      for (int n = 0; n < 64; ++n) {
        auto parts = ReceiveAll(im.router);
        if (parts.empty()) break;
        handle_request(std::move(parts));
      }
    }
    if (items[1].revents & ZMQ_POLLIN) {
      for (int n = 0; n < 64; ++n) {
        auto parts = ReceiveAll(im.xpub);
        if (parts.empty()) break;
        for (const auto& m : parts) handle_subscription(m);
      }
    }
    const int64_t now = util::MonotonicNs();
    std::optional<Snapshot> snap;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (fresh_) {
        snap = std::move(snapshot_);
        fresh_ = false;
      }
    }
    if (snap) {
      std::string png;  // encoded once for every request it answers
      for (auto it = im.pending.begin(); it != im.pending.end();) {
        if (it->after_seq != 0 && snap->seq <= it->after_seq) {  // 0: any frame, the next one offered
          ++it;
          continue;
        }
        if (png.empty()) {
          std::vector<uchar> bytes;
          // Huffman only: on camera noise as small as level 1 and a third faster
          // (node_camera_server_benchmark prints both).
          cv::imencode(".png", snap->gray, bytes,
                       {cv::IMWRITE_PNG_COMPRESSION, 1, cv::IMWRITE_PNG_STRATEGY, cv::IMWRITE_PNG_STRATEGY_HUFFMAN_ONLY});
          png.assign(bytes.begin(), bytes.end());
        }
        messages::CameraReply r;
        r.node_id = options_.node_id;
        r.seq = snap->seq;
        r.t_capture_ns = snap->t_capture_ns;
        r.image_width = snap->gray.cols;
        r.image_height = snap->gray.rows;
        r.png = png;
        count(&CameraServerCounters::frame_replies);  // before the reply, so a client that has it sees the count
        reply(it->envelope, r);
        it = im.pending.erase(it);
      }
      if (subscribed_ && now >= preview_due_ns) {
        publish_preview(*snap);
        preview_due_ns = now + preview_period_ns;
      }
    }
    for (auto it = im.pending.begin(); it != im.pending.end();) {
      if (now < it->deadline_ns) {
        ++it;
        continue;
      }
      count(&CameraServerCounters::error_replies);
      error_reply(it->envelope, "no frame after seq " + std::to_string(it->after_seq) + " within the request's wait (is the camera delivering?)");
      it = im.pending.erase(it);
    }
    wanted_ = !im.pending.empty() || (subscribed_ && util::MonotonicNs() >= preview_due_ns);
  }
}

std::unique_ptr<CameraServer> StartCameraServer(const CameraServerOptions& options, const std::string& zone_path,
                                                const std::string& field_path) {
  auto read = [](const std::string& path) -> std::string {
    if (path.empty()) return "";
    std::ifstream in(path, std::ios::binary);
    std::ostringstream text;
    if (!in || !(text << in.rdbuf())) throw util::ConfigError(path, "", "cannot read the file to serve it (--serve)");
    return text.str();
  };
  const std::string zone_yaml = read(zone_path), field_yaml = read(field_path);
  auto server = std::make_unique<CameraServer>(options);
  server->SetZone(zone_yaml, field_yaml);
  BE_LOG_INFO("--serve: frames and zone files at {} (as {}), preview at {} ({} Hz at most, {} px wide, only while subscribed)",
              options.endpoint, AdvertisedEndpoint(options.endpoint, HostName()), server->preview_endpoint(), options.preview_fps,
              options.preview_width);
  return server;
}

}  // namespace birdseye::node
