#include "node/site_client.h"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <stdexcept>

#include <spdlog/fmt/fmt.h>
#include <zmq.hpp>

#include "core/util/config_error.h"
#include "core/util/logging.h"
#include "core/wire/wire.h"

namespace birdseye::node {
namespace {

namespace fs = std::filesystem;

constexpr char kFieldFile[] = "field.yaml";
constexpr char kCurrent[] = "current";
constexpr char kIncoming[] = ".incoming";

std::string ZoneFile(const std::string& node_id) { return "zones/" + node_id + ".yaml"; }

// A site-relative path that stays inside the folder: no absolute path, no "..", no empty part.
bool SafeRelative(const std::string& path) {
  if (path.empty() || path[0] == '/') return false;
  for (const auto& part : fs::path(path)) {
    if (part == ".." || part == "." || part.empty()) return false;
  }
  return true;
}

// Writes bytes to path and flushes them to the disk (a Pi loses power without warning).
void WriteDurably(const fs::path& path, const std::string& bytes) {
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) throw util::ConfigError(path.string(), "", std::string("--cache-dir: cannot write: ") + std::strerror(errno));
  size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      const int err = errno;
      ::close(fd);
      throw util::ConfigError(path.string(), "", std::string("--cache-dir: cannot write: ") + std::strerror(err));
    }
    done += static_cast<size_t>(n);
  }
  ::fsync(fd);
  ::close(fd);
}

void SyncFolder(const fs::path& dir) {
  const int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) return;
  ::fsync(fd);
  ::close(fd);
}

// Re-throws a loader's error with the file named by its site-relative path instead of the
// folder it was loaded from.
[[noreturn]] void RethrowNamed(const util::ConfigError& e, const std::string& relative, const std::string& name) {
  const std::string what = e.what();
  const std::string file = e.file();
  const std::string named = name.empty() ? relative : name + " " + relative;
  std::string rest = what.rfind(file, 0) == 0 ? what.substr(file.size()) : ": " + what;
  if (rest.rfind(": ", 0) == 0) rest = rest.substr(2);
  throw util::ConfigError(named, "", rest);
}

}  // namespace

bool SiteClientOptions::Check(std::string* why) const {
  auto fail = [why](const std::string& reason) { return util::Reject(why, reason); };
  if (endpoint.empty() || endpoint.find("://") == std::string::npos) {
    return fail("--site-endpoint: expected the aggregator's site endpoint, e.g. tcp://HOST:5558, got '" + endpoint + "'");
  }
  if (node_id.empty() || node_id.find('/') != std::string::npos || node_id[0] == '.') {
    return fail("--node-id: expected a name for zones/<node-id>.yaml (no '/', not starting with '.'), got '" + node_id + "'");
  }
  if (cache_dir.empty()) return fail("--cache-dir: expected a folder, got none");
  if (!(poll_s >= 0.05 && poll_s <= 3600)) return fail("--site-poll: expected 0.05..3600 s, got " + util::FormatNumber(poll_s));
  if (!(reply_timeout_s > 0 && reply_timeout_s <= 3600)) {
    return fail("site reply timeout: expected (0, 3600] s, got " + util::FormatNumber(reply_timeout_s));
  }
  return true;
}

std::string EndpointWithPortOffset(const std::string& endpoint, int offset) {
  const auto colon = endpoint.rfind(':');
  if (colon == std::string::npos) return "";
  const std::string port = endpoint.substr(colon + 1);
  if (port.empty() || port.size() > 5 || !std::all_of(port.begin(), port.end(), ::isdigit)) return "";
  const int moved = std::stoi(port) + offset;
  if (moved < 1 || moved > 65535) return "";
  return endpoint.substr(0, colon + 1) + std::to_string(moved);
}

std::string DefaultSiteEndpoint(const std::string& ingest) { return EndpointWithPortOffset(ingest, 3); }

std::string DefaultCacheDir(const std::string& node_id) {
  const char* state = std::getenv("STATE_DIRECTORY");
  if (state && *state) {
    std::string first = state;
    first = first.substr(0, first.find(':'));  // systemd joins several StateDirectory= entries with ':'
    return (fs::path(first) / ("site-" + node_id)).string();
  }
  const char* home = std::getenv("HOME");
  return (fs::path(home && *home ? home : ".") / ".cache" / "birdseye" / ("site-" + node_id)).string();
}

SiteConfig LoadSiteFolder(const std::string& dir, const std::string& node_id, const std::string& revision,
                          const std::string& name) {
  SiteConfig c;
  c.revision = revision;
  c.field_path = (fs::path(dir) / kFieldFile).string();
  c.zone_path = (fs::path(dir) / ZoneFile(node_id)).string();
  try {
    c.layout = field::LoadFieldLayout(c.field_path);
  } catch (const util::ConfigError& e) {
    RethrowNamed(e, kFieldFile, name);
  }
  try {
    c.zone = vision::LoadZone(c.zone_path);
  } catch (const util::ConfigError& e) {
    RethrowNamed(e, ZoneFile(node_id), name);
  }
  return c;
}

SiteCache::SiteCache(std::string dir, std::string node_id) : dir_(std::move(dir)), node_id_(std::move(node_id)) {}

std::optional<SiteConfig> SiteCache::Load(std::string* why) const {
  const fs::path current = fs::path(dir_) / kCurrent;
  std::error_code ec;
  const fs::path target = fs::read_symlink(current, ec);
  if (ec) {
    if (why) *why = "no cached site configuration in " + dir_;
    return std::nullopt;
  }
  const std::string folder = target.filename().string();
  if (folder.rfind("rev-", 0) != 0) {
    if (why) *why = current.string() + ": expected a link to rev-REVISION, got '" + target.string() + "'";
    return std::nullopt;
  }
  try {
    return LoadSiteFolder((fs::path(dir_) / target).string(), node_id_, folder.substr(4), "");
  } catch (const util::ConfigError& e) {
    if (why) *why = "the cached site configuration does not load: " + std::string(e.what());
    return std::nullopt;
  }
}

SiteConfig SiteCache::Store(const std::vector<messages::SiteFile>& files, const std::string& revision,
                            const SiteAccept& accept) {
  const fs::path root(dir_);
  std::error_code ec;
  fs::create_directories(root, ec);
  if (ec) throw util::ConfigError(dir_, "", "--cache-dir: cannot create the folder: " + ec.message());
  if (revision.empty() || !SafeRelative(revision) || revision.find('/') != std::string::npos) {
    throw util::ConfigError("site", "revision", "expected a digest, got '" + revision + "'");
  }
  // 1. Every file into a fresh temporary folder, then loaded from there.
  const fs::path incoming = root / kIncoming;
  fs::remove_all(incoming, ec);
  fs::create_directories(incoming, ec);
  if (ec) throw util::ConfigError(incoming.string(), "", "--cache-dir: cannot create: " + ec.message());
  SiteConfig config;
  try {
    for (const auto& f : files) {
      if (!SafeRelative(f.path)) throw util::ConfigError("site", "files", "refused the file path '" + f.path + "'");
      const fs::path path = incoming / f.path;
      fs::create_directories(path.parent_path(), ec);
      WriteDurably(path, f.content);
    }
    config = LoadSiteFolder(incoming.string(), node_id_, revision, "site");
  } catch (const std::exception&) {
    fs::remove_all(incoming, ec);
    throw;
  }
  std::string why;
  if (accept && !accept(config, &why)) {
    fs::remove_all(incoming, ec);
    throw std::runtime_error(why);
  }
  SyncFolder(incoming);
  // 2. The folder renamed to its revision's name, 3. `current` swapped to it by rename.
  const std::string name = "rev-" + revision;
  const fs::path folder = root / name;
  fs::remove_all(folder, ec);
  fs::rename(incoming, folder, ec);
  if (ec) throw util::ConfigError(folder.string(), "", "--cache-dir: cannot rename into place: " + ec.message());
  const fs::path link_tmp = root / ".current.tmp";
  fs::remove(link_tmp, ec);
  fs::create_symlink(name, link_tmp, ec);
  if (!ec) fs::rename(link_tmp, root / kCurrent, ec);
  if (ec) throw util::ConfigError((root / kCurrent).string(), "", "--cache-dir: cannot swap the link: " + ec.message());
  SyncFolder(root);
  // 4. Older revisions go.
  for (const auto& item : fs::directory_iterator(root, ec)) {
    const std::string n = item.path().filename().string();
    if (n.rfind("rev-", 0) == 0 && n != name) fs::remove_all(item.path(), ec);
  }
  config.zone_path = (folder / ZoneFile(node_id_)).string();
  config.field_path = (folder / kFieldFile).string();
  return config;
}

SiteClient::SiteClient(const SiteClientOptions& options)
    : options_(options), cache_(options.cache_dir, options.node_id), context_(std::make_unique<zmq::context_t>(1)) {
  if (!options.Check()) std::abort();
  socket_ = std::make_unique<zmq::socket_t>(*context_, zmq::socket_type::dealer);
  socket_->set(zmq::sockopt::linger, 0);
  // Requests are queued only to a connected aggregator: none piles up while it is down.
  socket_->set(zmq::sockopt::immediate, 1);
  socket_->set(zmq::sockopt::sndhwm, 4);
  net::Secure(socket_.get(), net::SocketKind::kSite, options.curve);
  socket_->connect(options.endpoint);
}

SiteClient::~SiteClient() = default;

std::optional<SiteConfig> SiteClient::LoadCache(std::string* why) {
  auto config = cache_.Load(why);
  if (config) {
    revision_ = config->revision;
    confirmed_ = false;
  }
  return config;
}

std::string SiteClient::source() const {
  if (revision_.empty()) return "";
  return confirmed_ ? "site" : "cache";
}

void SiteClient::Send(int64_t now_ns) {
  // A reply to an earlier, timed-out request would describe an older state: drop it.
  zmq::message_t stale;
  while (socket_->recv(stale, zmq::recv_flags::dontwait)) {
  }
  messages::SiteRequest request;
  request.node_id = options_.node_id;
  request.have_revision = revision_;
  next_ns_ = now_ns + static_cast<int64_t>(options_.poll_s * 1e9);
  if (socket_->send(zmq::buffer(wire::Encode(request)), zmq::send_flags::dontwait)) {
    ++stats_.requests;
    in_flight_ = true;
    sent_ns_ = now_ns;
  } else if (reachable_) {
    reachable_ = false;  // not connected
    BE_LOG_WARN("site: {} not reachable; running {}", options_.endpoint,
                revision_.empty() ? "camera-only" : "revision " + revision_);
  }
}

std::optional<SiteConfig> SiteClient::Poll(int64_t now_ns) {
  if (in_flight_) {
    zmq::message_t reply;
    if (socket_->recv(reply, zmq::recv_flags::dontwait)) {
      in_flight_ = false;
      ++stats_.replies;
      if (!reachable_) BE_LOG_INFO("site: {} answers", options_.endpoint);
      reachable_ = true;
      return Take(reply.to_string());
    }
    if (now_ns - sent_ns_ > static_cast<int64_t>(options_.reply_timeout_s * 1e9)) {
      in_flight_ = false;
      ++stats_.timeouts;
      if (reachable_) BE_LOG_WARN("site: no answer from {} within {} s", options_.endpoint, options_.reply_timeout_s);
      reachable_ = false;
    }
    return std::nullopt;
  }
  if (now_ns >= next_ns_) Send(now_ns);
  return std::nullopt;
}

std::optional<SiteConfig> SiteClient::Take(const std::string& bytes) {
  std::string why;
  const auto reply = wire::DecodeSiteReply(bytes, &why);
  if (!reply) {
    ++stats_.malformed;
    BE_LOG_WARN("site: dropped a malformed reply from {}: {}", options_.endpoint, why);
    return std::nullopt;
  }
  if (reply->files.empty() && !reply->unchanged) {
    // No configuration for this node: no zone file yet, or none that ever loaded.
    const std::string error = reply->error.empty() ? "the site's reply has neither files nor unchanged" : reply->error;
    if (error != error_) BE_LOG_WARN("site: {}", error);
    error_ = error;
    return std::nullopt;
  }
  // reply->error with files: the aggregator refused a newer edit and serves the last good one.
  if (!reply->error.empty() && reply->error != error_) BE_LOG_WARN("site: {}", reply->error);
  if (reply->unchanged || reply->revision == revision_) {
    if (!confirmed_ && !revision_.empty()) BE_LOG_INFO("site: revision {} confirmed by {}", revision_, options_.endpoint);
    confirmed_ = !revision_.empty();
    if (reply->revision == revision_) error_ = reply->error;
    return std::nullopt;
  }
  if (reply->revision == refused_revision_) return std::nullopt;  // refused already; error_ says why
  try {
    SiteConfig config = cache_.Store(reply->files, reply->revision, accept_);
    ++stats_.applied;
    BE_LOG_INFO("site: revision {} loaded ({}, calibration {}){}", reply->revision, ZoneFile(options_.node_id),
                config.zone.calibration_id, revision_.empty() ? "" : ", replacing " + revision_);
    revision_ = reply->revision;
    confirmed_ = true;
    error_ = reply->error;
    return config;
  } catch (const std::exception& e) {  // ConfigError, accept's refusal, a cache that cannot be written
    ++stats_.refused;
    refused_revision_ = reply->revision;
    error_ = e.what();
    BE_LOG_WARN("site: refused revision {}: {}; {}", reply->revision, error_,
                revision_.empty() ? "no configuration yet (camera-only)" : "keeping revision " + revision_);
    return std::nullopt;
  }
}

void SiteClient::Refuse(const std::string& revision, const std::string& why) {
  ++stats_.refused;
  refused_revision_ = revision;
  error_ = why;
  BE_LOG_WARN("site: refused revision {}: {}", revision, why);
  if (revision_ == revision) {
    revision_.clear();  // the caller runs camera-only now
    confirmed_ = false;
  }
}

}  // namespace birdseye::node
