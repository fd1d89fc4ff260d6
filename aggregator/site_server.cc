#include "aggregator/site_server.h"

#include "aggregator/access.h"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>

#include <spdlog/fmt/fmt.h>
#include <zmq.hpp>

#include "core/field/field_layout.h"
#include "core/util/config_error.h"
#include "core/util/logging.h"
#include "core/vision/zone.h"
#include "core/wire/wire.h"

namespace birdseye::aggregator {
namespace {

namespace fs = std::filesystem;

constexpr char kFieldFile[] = "field.yaml";

// FNV-1a, 64 bit, as hex: the site's content digests are for telling versions apart, not for
// security.
std::string Digest(const std::string& bytes) {
  uint64_t h = 1469598103934665603ull;
  for (unsigned char c : bytes) h = (h ^ c) * 1099511628211ull;
  char text[17];
  std::snprintf(text, sizeof(text), "%016llx", static_cast<unsigned long long>(h));
  return text;
}

// The whole file, or nullopt when it cannot be read.
std::optional<std::string> ReadFile(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return std::nullopt;
  std::ostringstream s;
  s << in.rdbuf();
  if (in.bad()) return std::nullopt;
  return s.str();
}

std::string ZonePath(const std::string& node_id) { return "zones/" + node_id + ".yaml"; }

}  // namespace

bool SiteServerOptions::Check(std::string* why) const {
  auto fail = [why](const std::string& reason) { return util::Reject(why, reason); };
  if (!dir.empty() && !fs::is_directory(dir)) return fail("--site: expected a folder holding field.yaml and zones/, got '" + dir + "'");
  if (!endpoint.empty() && endpoint.find("://") == std::string::npos) {
    return fail("--site-endpoint: expected an endpoint such as tcp://*:5558, got '" + endpoint + "'");
  }
  if (!(scan_period_s >= 0.05 && scan_period_s <= 60)) {
    return fail("site scan period: expected 0.05..60 s, got " + util::FormatNumber(scan_period_s));
  }
  return true;
}

std::string DefaultSiteEndpoint(const std::string& listen) {
  const auto colon = listen.rfind(':');
  if (colon == std::string::npos) return "";
  const std::string port = listen.substr(colon + 1);
  if (port.empty() || port.size() > 5 || !std::all_of(port.begin(), port.end(), ::isdigit)) return "";
  const int site_port = std::stoi(port) + 3;
  if (site_port > 65535) return "";
  return listen.substr(0, colon + 1) + std::to_string(site_port);
}

SiteFolder::SiteFolder(std::string dir) : dir_(std::move(dir)) {}

void SiteFolder::Check(const std::string& relative, int64_t now_ns, std::vector<messages::Event>* events) {
  Entry& entry = files_[relative];
  const fs::path path = fs::path(dir_) / relative;
  const std::optional<std::string> content = ReadFile(path);
  const std::string digest = content ? Digest(*content) : "missing";
  if (digest == entry.seen_digest) return;
  std::string error;
  if (!content) {
    error = path.string() + ": missing or unreadable";
  } else {
    try {
      if (relative == kFieldFile) {
        field::LoadFieldLayout(path.string());
      } else {
        vision::LoadZone(path.string());
      }
    } catch (const std::exception& e) {
      error = e.what();
    }
    // An editor may be writing the file while it is loaded: take a verdict only on content that
    // stayed the same through the load; the next check sees the finished file.
    if (ReadFile(path) != content) return;
  }
  entry.seen_digest = digest;
  entry.error = error;
  if (error.empty()) {
    if (entry.has_good && entry.good == *content) return;
    BE_LOG_INFO("site: {} {} (digest {})", relative, entry.has_good ? "changed: serving the new version" : "loaded", digest);
    entry.good = *content;
    entry.has_good = true;
    if (relative == kFieldFile && ++field_changes_ > 1) {
      BE_LOG_WARN("site: {} changed: the nodes get it now; the aggregator reads its own field at start only (restart it "
                  "for regions, lines and robots of the new one)", relative);
    }
    return;
  }
  BE_LOG_WARN("site: refused {}: {}; {}", relative, error,
              entry.has_good ? "the last good version stays served" : "nothing is served for it");
  messages::Event event{now_ns, messages::EventKind::kConfigRefused, relative, error};
  events->push_back(event);
}

std::vector<messages::Event> SiteFolder::Scan(int64_t now_ns) {
  std::vector<messages::Event> events;
  Check(kFieldFile, now_ns, &events);
  std::vector<std::string> zones;
  std::error_code ec;
  for (const auto& item : fs::directory_iterator(fs::path(dir_) / "zones", ec)) {
    const fs::path& p = item.path();
    if (p.extension() != ".yaml" || p.filename().string()[0] == '.') continue;  // editors' swap and temp files
    if (!item.is_regular_file(ec)) continue;
    zones.push_back("zones/" + p.filename().string());
  }
  for (auto it = files_.begin(); it != files_.end();) {
    if (it->first != kFieldFile && std::find(zones.begin(), zones.end(), it->first) == zones.end()) {
      BE_LOG_INFO("site: {} was removed; no longer served", it->first);
      it = files_.erase(it);
    } else {
      ++it;
    }
  }
  for (const auto& zone : zones) Check(zone, now_ns, &events);
  return events;
}

const std::string& SiteFolder::field_content() const {
  static const std::string kNone;
  const auto it = files_.find(kFieldFile);
  return it != files_.end() && it->second.has_good ? it->second.good : kNone;
}

std::string SiteFolder::Revision(const std::string& node_id) const {
  const auto field = files_.find(kFieldFile);
  const auto zone = files_.find(ZonePath(node_id));
  if (field == files_.end() || !field->second.has_good || zone == files_.end() || !zone->second.has_good) return "";
  // The paths are part of it, so that the same bytes under another name are another revision.
  return Digest(std::string(kFieldFile) + '\0' + field->second.good + '\0' + zone->first + '\0' + zone->second.good);
}

messages::SiteReply SiteFolder::Answer(const messages::SiteRequest& request) const {
  messages::SiteReply reply;
  const std::string zone_path = ZonePath(request.node_id);
  if (request.node_id.empty() || request.node_id.find('/') != std::string::npos || request.node_id[0] == '.') {
    reply.error = "node id '" + request.node_id + "' cannot name a file in " + dir_ + "/zones";
    return reply;
  }
  const auto zone = files_.find(zone_path);
  if (zone == files_.end()) {
    reply.error = "no " + zone_path + " in " + dir_;
    return reply;
  }
  if (!zone->second.has_good) {
    reply.error = zone_path + " in " + dir_ + " has not loaded yet: " + zone->second.error;
    return reply;
  }
  const auto field = files_.find(kFieldFile);
  if (field == files_.end() || !field->second.has_good) {
    reply.error = std::string(kFieldFile) + " in " + dir_ + " has not loaded yet" +
                  (field == files_.end() ? "" : ": " + field->second.error);
    return reply;
  }
  reply.revision = Revision(request.node_id);
  // The newest content of a served file was refused: say so beside the last good version, so
  // that the node reports it (NodeStatus.config_error).
  for (const auto* entry : {&field->second, &zone->second}) {
    if (!entry->error.empty()) reply.error = entry->error + " (refused; the last good version is served)";
  }
  if (request.have_revision == reply.revision) {
    reply.unchanged = true;
    return reply;
  }
  reply.files.push_back({kFieldFile, field->second.good});
  reply.files.push_back({zone_path, zone->second.good});
  return reply;
}

SiteServer::SiteServer(zmq::context_t* context, const SiteServerOptions& options, const std::string& listen, int64_t now_ns)
    : options_(options),
      endpoint_(options.endpoint.empty() ? DefaultSiteEndpoint(listen) : options.endpoint),
      folder_(options.dir) {
  if (!fs::is_directory(options.dir)) {
    throw util::ConfigError(options.dir, "", "--site: expected a folder holding field.yaml and zones/");
  }
  if (endpoint_.empty()) {
    throw util::ConfigError(listen, "", "--site-endpoint: no default: the --listen endpoint has no numeric port; give one");
  }
  socket_ = std::make_unique<zmq::socket_t>(*context, zmq::socket_type::router);
  socket_->set(zmq::sockopt::linger, 0);
  try {
    net::Secure(socket_.get(), net::SocketKind::kSite, options.curve);
    socket_->bind(endpoint_);
    endpoint_ = socket_->get(zmq::sockopt::last_endpoint);  // the port chosen for "tcp://HOST:*"
  } catch (const zmq::error_t& e) {
    throw util::ConfigError(endpoint_, "", std::string("--site-endpoint: cannot bind: ") + e.what());
  }
  initial_events_ = Tick(now_ns);
}

SiteServer::~SiteServer() = default;

zmq::socket_t& SiteServer::socket() { return *socket_; }

void SiteServer::HandleRequests() {
  for (int k = 0; k < 100; ++k) {
    // ROUTER: [client id, (REQ's empty delimiter and any envelope), body].
    std::vector<zmq::message_t> parts;
    zmq::message_t part;
    try {
      while (socket_->recv(part, zmq::recv_flags::dontwait)) {
        const bool more = part.more();
        parts.push_back(std::move(part));
        if (!more) break;
      }
    } catch (const zmq::error_t& e) {
      BE_LOG_WARN("site: receive failed: {}", e.what());
      return;
    }
    if (parts.empty()) return;
    ++stats_.requests;
    messages::SiteReply reply;
    if (parts.size() < 2) {
      ++stats_.malformed;
      continue;  // nothing to answer to
    }
    std::string why;
    const auto request = wire::DecodeSiteRequest(parts.back().to_string(), &why);
    if (!request) {
      ++stats_.malformed;
      reply.error = "malformed SiteRequest: " + why;
      BE_LOG_DEBUG("site: {} ({} so far)", reply.error, stats_.malformed);
    } else if (const Sender sender = options_.sender_of ? options_.sender_of(parts.back()) : Sender{net::UserIdOf(parts.back())};
               const auto refusal = CheckAccess(sender, "site", request->node_id)) {
      // A node is served only its own zone (keys on): the reply says why, nothing else.
      ++stats_.denied;
      reply.error = "refused: " + refusal->detail;
      if ((stats_.denied & (stats_.denied - 1)) == 0) {  // 1st, 2nd, 4th, 8th...: a limited rate without a clock
        BE_LOG_WARN("site: refused a request from {} ({}: {}); {} refused so far", sender.identity, refusal->reason,
                    refusal->detail, stats_.denied);
      }
    } else {
      reply = folder_.Answer(*request);
      if (reply.unchanged) ++stats_.unchanged;
      else if (!reply.files.empty()) ++stats_.served;
      if (!reply.error.empty()) BE_LOG_DEBUG("site: {}: {}", request->node_id, reply.error);
    }
    const std::string bytes = wire::Encode(reply);
    for (size_t i = 0; i + 1 < parts.size(); ++i) {
      socket_->send(parts[i], zmq::send_flags::sndmore | zmq::send_flags::dontwait);
    }
    socket_->send(zmq::buffer(bytes), zmq::send_flags::dontwait);
  }
}

std::vector<messages::Event> SiteServer::Tick(int64_t now_ns) {
  if (now_ns < next_scan_ns_) return {};
  next_scan_ns_ = now_ns + static_cast<int64_t>(options_.scan_period_s * 1e9);
  auto events = folder_.Scan(now_ns);
  stats_.refused += events.size();
  return events;
}

}  // namespace birdseye::aggregator
