#include "remote/camera_client.h"

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cmath>
#include <vector>

#include <opencv2/imgcodecs.hpp>
#include <zmq.hpp>

#include "core/util/config_error.h"
#include "core/util/clock.h"
#include "core/util/image_header.h"
#include "core/wire/wire.h"
#include "net/security.h"

namespace birdseye::remote {
namespace {

// "tcp://HOST:PORT" split at the last colon; nullopt without a numeric port.
std::optional<std::pair<std::string, int>> SplitPort(const std::string& endpoint) {
  if (endpoint.rfind("tcp://", 0) != 0) return std::nullopt;
  const auto colon = endpoint.rfind(':');
  if (colon == std::string::npos || colon < 6) return std::nullopt;
  const std::string port = endpoint.substr(colon + 1);
  if (port.empty() || port.size() > 5 || !std::all_of(port.begin(), port.end(), [](unsigned char c) { return std::isdigit(c); })) {
    return std::nullopt;
  }
  if (colon == 6) return std::nullopt;  // no host
  return std::make_pair(endpoint.substr(0, colon), std::stoi(port));
}

std::string Seconds(double s) { return util::FormatNumber(s) + " s"; }

}  // namespace

std::string PreviewEndpoint(const std::string& serve_endpoint) {
  const auto split = SplitPort(serve_endpoint);
  if (!split || split->second < 1 || split->second >= 65535) return "";
  return split->first + ":" + std::to_string(split->second + 1);
}

bool CameraClientOptions::Check(std::string* why) const {
  if (PreviewEndpoint(endpoint).empty()) {
    return util::Reject(why, "--node: expected tcp://HOST:PORT (the node's --serve endpoint, e.g. tcp://pi-zone3:5560), got '" +
                                 endpoint + "'");
  }
  if (!(timeout_s >= 0.1 && timeout_s <= 600)) {
    return util::Reject(why, "--timeout: expected 0.1..600 s, got " + util::FormatNumber(timeout_s));
  }
  return true;
}

struct CameraClient::Impl {
  zmq::context_t context{1};
  std::unique_ptr<zmq::socket_t> socket;
};

CameraClient::CameraClient(const CameraClientOptions& options) : options_(options), impl_(std::make_unique<Impl>()) {
  std::string why;
  if (!options.Check(&why)) throw util::ConfigError(options.endpoint, "", why);
  impl_->socket = std::make_unique<zmq::socket_t>(impl_->context, zmq::socket_type::req);
  impl_->socket->set(zmq::sockopt::linger, 0);
  net::Secure(impl_->socket.get(), net::SocketKind::kCamera);
  try {
    impl_->socket->connect(options.endpoint);
  } catch (const zmq::error_t& e) {
    throw util::ConfigError(options.endpoint, "", std::string("--node: cannot connect: ") + e.what());
  }
}

CameraClient::~CameraClient() = default;

std::optional<messages::CameraReply> CameraClient::Request(const messages::CameraRequest& request, std::string* why) {
  const std::string& ep = options_.endpoint;
  auto fail = [&](const std::string& reason) -> std::optional<messages::CameraReply> {
    if (why) *why = ep + ": " + reason;
    return std::nullopt;
  };
  auto& socket = impl_->socket;
  if (!socket) {
    // Lazy pirate: a REQ socket whose reply was lost is stuck waiting for it; a new one is not.
    socket = std::make_unique<zmq::socket_t>(impl_->context, zmq::socket_type::req);
    socket->set(zmq::sockopt::linger, 0);
    net::Secure(socket.get(), net::SocketKind::kCamera);
    socket->connect(ep);
  }
  const std::string bytes = wire::Encode(request);
  if (!socket->send(zmq::buffer(bytes), zmq::send_flags::dontwait)) {
    socket.reset();
    return fail("cannot send the request");
  }
  const int64_t deadline_ns = util::MonotonicNs() + static_cast<int64_t>(options_.timeout_s * 1e9);
  while (true) {
    const int64_t left_ms = (deadline_ns - util::MonotonicNs()) / 1'000'000;
    if (left_ms <= 0) break;
    zmq::pollitem_t item{socket->handle(), 0, ZMQ_POLLIN, 0};
    zmq::poll(&item, 1, std::chrono::milliseconds(left_ms));
    if (!(item.revents & ZMQ_POLLIN)) continue;
    std::vector<zmq::message_t> parts;
    zmq::message_t part;
    do {
      if (!socket->recv(part, zmq::recv_flags::none)) break;
      parts.push_back(std::move(part));
    } while (socket->get(zmq::sockopt::rcvmore));
    if (parts.size() != 1) return fail("malformed reply: " + std::to_string(parts.size()) + " message parts, expected 1");
    std::string decode_why;
    auto reply = wire::DecodeCameraReply(parts[0].to_string(), &decode_why);
    if (!reply) return fail("malformed reply: " + decode_why);
    if (!reply->error.empty()) return fail(reply->error);
    return reply;
  }
  socket.reset();
  return fail("no reply within " + Seconds(options_.timeout_s) + " (is birdseye-node running with --serve there?)");
}

std::optional<RemoteFrame> CameraClient::Grab(uint64_t after_seq, std::string* why) {
  messages::CameraRequest request;
  request.what = messages::CameraRequest::What::kFrame;
  request.after_seq = after_seq;
  // The node's wait leaves a quarter of the timeout for encoding and transfer.
  request.timeout_ms = static_cast<uint32_t>(std::max(1.0, options_.timeout_s * 750));
  auto reply = Request(request, why);
  if (!reply) return std::nullopt;
  const std::string& ep = options_.endpoint;
  auto fail = [&](const std::string& reason) -> std::optional<RemoteFrame> {
    if (why) *why = ep + ": " + reason;
    return std::nullopt;
  };
  if (after_seq != 0 && reply->seq <= after_seq) {
    return fail("reply carries frame " + std::to_string(reply->seq) + ", not one after " + std::to_string(after_seq));
  }
  // The size from the PNG's header first: a node (or anyone answering for it) cannot make us
  // allocate more than the reply says, nor more than util::kMaxImagePixels.
  std::string header_why;
  const auto header = util::ReadImageHeaderBytes(reply->png, &header_why);
  if (!header || header->format != "PNG") {
    return fail("frame " + std::to_string(reply->seq) + ": not a PNG" + (header ? " (" + header->format + ")" : ": " + header_why));
  }
  if (header->width != reply->image_width || header->height != reply->image_height) {
    return fail("frame " + std::to_string(reply->seq) + ": the PNG is " + std::to_string(header->width) + "x" +
                std::to_string(header->height) + " but the reply says " + std::to_string(reply->image_width) + "x" +
                std::to_string(reply->image_height));
  }
  if (!util::CheckImageBytes(reply->png, util::kMaxImagePixels, &header_why)) {
    return fail("frame " + std::to_string(reply->seq) + ": " + header_why);
  }
  cv::Mat gray;
  try {
    gray = cv::imdecode(cv::Mat(1, static_cast<int>(reply->png.size()), CV_8UC1, const_cast<char*>(reply->png.data())),
                        cv::IMREAD_UNCHANGED);
  } catch (const cv::Exception& e) {
    gray.release();
  }
  if (gray.empty()) return fail("frame " + std::to_string(reply->seq) + ": the PNG does not decode");
  if (gray.type() != CV_8UC1) return fail("frame " + std::to_string(reply->seq) + ": the PNG is not 8-bit grey");
  if (gray.cols != static_cast<int>(reply->image_width) || gray.rows != static_cast<int>(reply->image_height)) {
    return fail("frame " + std::to_string(reply->seq) + ": the PNG is " + std::to_string(gray.cols) + "x" +
                std::to_string(gray.rows) + " but the reply says " + std::to_string(reply->image_width) + "x" +
                std::to_string(reply->image_height));
  }
  RemoteFrame frame;
  frame.gray = gray;
  frame.seq = reply->seq;
  frame.t_capture_ns = reply->t_capture_ns;
  frame.node_id = reply->node_id;
  return frame;
}

std::optional<RemoteZone> CameraClient::Zone(std::string* why) {
  messages::CameraRequest request;
  request.what = messages::CameraRequest::What::kZone;
  auto reply = Request(request, why);
  if (!reply) return std::nullopt;
  return RemoteZone{reply->node_id, reply->zone_yaml, reply->field_yaml};
}

struct PreviewSubscriber::Impl {
  zmq::context_t context{1};
  zmq::socket_t socket{context, zmq::socket_type::sub};
};

PreviewSubscriber::PreviewSubscriber(const std::string& serve_endpoint)
    : impl_(std::make_unique<Impl>()), endpoint_(PreviewEndpoint(serve_endpoint)) {
  if (endpoint_.empty()) {
    throw util::ConfigError(serve_endpoint, "", "expected the node's serve endpoint tcp://HOST:PORT (the preview is at PORT + 1)");
  }
  impl_->socket.set(zmq::sockopt::linger, 0);
  impl_->socket.set(zmq::sockopt::rcvhwm, 4);
  net::Secure(&impl_->socket, net::SocketKind::kCamera);
  impl_->socket.set(zmq::sockopt::subscribe, wire::kTopicPreview);
  try {
    impl_->socket.connect(endpoint_);
  } catch (const zmq::error_t& e) {
    throw util::ConfigError(endpoint_, "", std::string("cannot connect: ") + e.what());
  }
}

PreviewSubscriber::~PreviewSubscriber() = default;

std::optional<PreviewFrame> PreviewSubscriber::Next(int timeout_ms, std::string* why) {
  auto fail = [&](const std::string& reason) -> std::optional<PreviewFrame> {
    if (why) *why = endpoint_ + ": " + reason;
    return std::nullopt;
  };
  zmq::pollitem_t item{impl_->socket.handle(), 0, ZMQ_POLLIN, 0};
  zmq::poll(&item, 1, std::chrono::milliseconds(std::max(0, timeout_ms)));
  if (!(item.revents & ZMQ_POLLIN)) return fail("no preview within " + std::to_string(timeout_ms) + " ms");
  std::vector<zmq::message_t> parts;
  zmq::message_t part;
  do {
    if (!impl_->socket.recv(part, zmq::recv_flags::none)) break;
    parts.push_back(std::move(part));
  } while (impl_->socket.get(zmq::sockopt::rcvmore));
  if (parts.size() != 2 || parts[0].to_string() != wire::kTopicPreview) {
    ++malformed_;
    return fail("malformed preview: expected 2 parts under topic " + std::string(wire::kTopicPreview));
  }
  std::string decode_why;
  auto preview = wire::DecodePreview(parts[1].to_string(), &decode_why);
  if (!preview) {
    ++malformed_;
    return fail("malformed preview: " + decode_why);
  }
  PreviewFrame frame;
  std::string header_why;
  if (!util::CheckImageBytes(preview->jpeg, util::kMaxImagePixels, &header_why)) {
    ++malformed_;
    return fail("preview " + std::to_string(preview->seq) + ": " + header_why);
  }
  try {
    frame.image = cv::imdecode(cv::Mat(1, static_cast<int>(preview->jpeg.size()), CV_8UC1, const_cast<char*>(preview->jpeg.data())),
                               cv::IMREAD_GRAYSCALE);
  } catch (const cv::Exception& e) {
    frame.image.release();
  }
  if (frame.image.empty()) {
    ++malformed_;
    return fail("preview " + std::to_string(preview->seq) + ": the JPEG does not decode");
  }
  frame.preview = std::move(*preview);
  ++received_;
  return frame;
}

}  // namespace birdseye::remote
