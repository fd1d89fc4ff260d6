#include "net/authorizer.h"

#include <sys/stat.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <filesystem>
#include <iterator>
#include <stdexcept>

#include <spdlog/fmt/fmt.h>
#include <zmq.hpp>

#include "core/util/clock.h"
#include "core/util/config_error.h"
#include "core/util/logging.h"
#include "core/util/rate_limiter.h"
#include "net/keys.h"

namespace birdseye::net {

namespace {
namespace fs = std::filesystem;
constexpr const char* kRoles[] = {"nodes", "robots", "viewers"};

// The ZAP reply's metadata (ZMTP property list: a 1-byte name length, the name, a 4-byte
// big-endian value length, the value) carrying the admitted key as "X-Key".
std::string KeyProperty(const std::string& key_z85) {
  static const std::string name = "X-Key";
  std::string m;
  m += static_cast<char>(name.size());
  m += name;
  const uint32_t n = static_cast<uint32_t>(key_z85.size());
  for (int shift = 24; shift >= 0; shift -= 8) m += static_cast<char>((n >> shift) & 0xff);
  m += key_z85;
  return m;
}

// Names, sizes and change times of everything under dir that a scan reads: equal signatures,
// equal keys.
std::string TreeSignature(const std::string& dir) {
  std::string s;
  std::error_code ec;
  auto add = [&s](const fs::path& p) {
    struct stat st {};
    if (::stat(p.c_str(), &st) != 0) return;
    s += fmt::format("{}|{}|{}.{}|{}\n", p.string(), st.st_size, st.st_mtim.tv_sec, st.st_mtim.tv_nsec, st.st_ino);
  };
  add(dir);
  for (const char* role : kRoles) {
    const fs::path sub = fs::path(dir) / role;
    add(sub);
    std::vector<fs::path> files;
    for (fs::directory_iterator it(sub, ec), end; !ec && it != end; it.increment(ec)) files.push_back(it->path());
    std::sort(files.begin(), files.end());
    for (const auto& f : files) add(f);
  }
  return s;
}

std::string Joined(const std::vector<std::string>& words) {
  std::string s;
  for (const auto& w : words) s += (s.empty() ? "" : " ") + w;
  return s;
}

std::string Z85(const std::string& binary_key) {
  std::array<char, 41> text{};
  if (binary_key.size() != 32 || !zmq_z85_encode(text.data(), reinterpret_cast<const uint8_t*>(binary_key.data()), 32)) {
    return "(not a CURVE key)";
  }
  return text.data();
}
}  // namespace

bool AuthorizerOptions::Check(std::string* why) const {
  std::error_code ec;
  if (dir.empty()) return util::Reject(why, "--authorized: expected a folder of nodes/, robots/, viewers/ *.public, got none");
  if (!fs::is_directory(dir, ec)) return util::Reject(why, "--authorized: " + dir + ": expected a folder of nodes/, robots/, viewers/ *.public");
  if (!(rescan_period_s >= 0.05 && rescan_period_s <= 60)) return util::Reject(why, "--authorized: the rescan period must be 0.05..60 s");
  return true;
}

std::map<std::string, std::string> ScanAuthorized(const std::string& dir, std::vector<std::string>* problems) {
  std::map<std::string, std::string> keys;
  auto problem = [problems](const std::string& p) {
    if (problems) problems->push_back(p);
  };
  std::error_code ec;
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    if (std::find(std::begin(kRoles), std::end(kRoles), name) == std::end(kRoles)) {
      problem(it->path().string() + ": ignored (expected only nodes/, robots/ and viewers/)");
    }
  }
  for (const char* role : kRoles) {
    const fs::path sub = fs::path(dir) / role;
    std::vector<fs::path> files;
    for (fs::directory_iterator it(sub, ec), end; !ec && it != end; it.increment(ec)) files.push_back(it->path());
    ec.clear();
    std::sort(files.begin(), files.end());
    for (const auto& f : files) {
      if (f.extension() != ".public") {
        // A secret key here is a mistake worth saying loudly; anything else is just ignored.
        problem(f.string() + (f.extension() == ".secret" ? ": a SECRET key in the authorized folder (move it away); ignored"
                                                         : ": ignored (expected NAME.public)"));
        continue;
      }
      const std::string identity = std::string(role) + "/" + f.stem().string();
      try {
        const std::string key = LoadKeyFile(f.string(), false);
        const auto [at, added] = keys.emplace(key, identity);
        if (!added) problem(f.string() + ": the same key as " + at->second + "; ignored");
      } catch (const util::ConfigError& e) {
        problem(std::string(e.what()) + "; ignored");
      }
    }
  }
  return keys;
}

struct Authorizer::Socket {
  explicit Socket(zmq::context_t* context) : rep(*context, zmq::socket_type::rep) {}
  zmq::socket_t rep;
};

Authorizer::Authorizer(zmq::context_t* context, const AuthorizerOptions& options) : options_(options), context_(context) {
  std::string why;
  if (!options.Check(&why)) throw std::invalid_argument(why);
  Reload(true);
  socket_ = std::make_unique<Socket>(context);
  try {
    socket_->rep.set(zmq::sockopt::linger, 0);
    socket_->rep.bind("inproc://zeromq.zap.01");
  } catch (const zmq::error_t& e) {
    throw std::invalid_argument(std::string("--authorized: cannot start the ZAP handler: ") + e.what());
  }
  thread_ = std::thread([this] { Loop(); });
}

Authorizer::~Authorizer() {
  stop_ = true;
  if (thread_.joinable()) thread_.join();
}

bool Authorizer::Current(const std::string& identity, const std::string& key) const {
  std::lock_guard<std::mutex> lock(mutex_);
  if (key.empty()) return identities_.count(identity) > 0;
  const auto it = identity_of_key_.find(key);
  return it != identity_of_key_.end() && it->second == identity;
}

AuthorizerStats Authorizer::stats() const {
  AuthorizerStats s;
  s.admitted = admitted_.load();
  s.denied = denied_.load();
  s.reloads = reloads_.load();
  std::lock_guard<std::mutex> lock(mutex_);
  s.keys = identity_of_key_.size();
  return s;
}

bool Authorizer::Reload(bool force) {
  std::string signature = TreeSignature(options_.dir);
  if (!force && signature == tree_signature_) return false;
  tree_signature_ = std::move(signature);
  std::vector<std::string> problems;
  auto keys = ScanAuthorized(options_.dir, &problems);
  for (const auto& p : problems) BE_LOG_WARN("authorized keys: {}", p);
  std::set<std::string> identities;
  for (const auto& [key, identity] : keys) identities.insert(identity);
  std::lock_guard<std::mutex> lock(mutex_);
  const bool changed = keys != identity_of_key_;
  if (!force && changed) {
    std::vector<std::string> added, removed;
    std::set_difference(identities.begin(), identities.end(), identities_.begin(), identities_.end(), std::back_inserter(added));
    std::set_difference(identities_.begin(), identities_.end(), identities.begin(), identities.end(), std::back_inserter(removed));
    BE_LOG_INFO("authorized keys reloaded from {}: {} keys; added [{}], revoked [{}]", options_.dir, keys.size(),
                Joined(added), Joined(removed));
    ++reloads_;
  } else if (force) {
    BE_LOG_INFO("authorized keys: {} from {}", keys.size(), options_.dir);
  }
  identity_of_key_ = std::move(keys);
  identities_ = std::move(identities);
  return changed;
}

void Authorizer::Loop() {
  util::RateLimiter denied_log(5'000'000'000);
  const int64_t period_ns = static_cast<int64_t>(options_.rescan_period_s * 1e9);
  int64_t next_scan = util::MonotonicNs() + period_ns;
  zmq::socket_t& rep = socket_->rep;
  while (!stop_) {
    zmq::pollitem_t item{rep.handle(), 0, ZMQ_POLLIN, 0};
    try {
      zmq::poll(&item, 1, std::chrono::milliseconds(100));
    } catch (const zmq::error_t&) {
      continue;  // EINTR
    }
    if (util::MonotonicNs() >= next_scan) {
      Reload(false);
      next_scan = util::MonotonicNs() + period_ns;
    }
    if (!(item.revents & ZMQ_POLLIN)) continue;
    // RFC 27 request: version, request id, domain, address, routing id, mechanism, credentials.
    std::vector<zmq::message_t> parts;
    zmq::message_t part;
    while (rep.recv(part, zmq::recv_flags::dontwait)) {
      const bool more = part.more();
      parts.push_back(std::move(part));
      if (!more) break;
    }
    if (parts.empty()) continue;
    // A REP socket must answer whatever it received; a short request is denied.
    auto part_text = [&parts](size_t i) { return i < parts.size() ? parts[i].to_string() : std::string(); };
    const std::string request_id = part_text(1), address = part_text(3), mechanism = part_text(5);
    std::string user_id, status = "400", text = "unknown key";
    const std::string key = mechanism == "CURVE" && parts.size() >= 7 ? Z85(parts[6].to_string()) : "";
    if (mechanism != "CURVE") {
      text = "CURVE required";
    } else {
      std::lock_guard<std::mutex> lock(mutex_);
      const auto it = identity_of_key_.find(key);
      if (it != identity_of_key_.end()) {
        user_id = it->second;
        status = "200";
        text = "OK";
      }
    }
    if (status == "200") {
      ++admitted_;
      BE_LOG_DEBUG("admitted {} from {}", user_id, address);
    } else {
      const uint64_t n = ++denied_;
      if (denied_log.Allow(util::MonotonicNs())) {
        BE_LOG_WARN("denied a {} handshake from {}: {} {} ({} denied so far)", mechanism, address, text,
                    key.empty() ? "" : ShortKey(key), n);
      }
    }
    try {
      rep.send(zmq::buffer(std::string("1.0")), zmq::send_flags::sndmore);
      rep.send(zmq::buffer(request_id), zmq::send_flags::sndmore);
      rep.send(zmq::buffer(status), zmq::send_flags::sndmore);
      rep.send(zmq::buffer(text), zmq::send_flags::sndmore);
      rep.send(zmq::buffer(user_id), zmq::send_flags::sndmore);
      rep.send(zmq::buffer(status == "200" ? KeyProperty(key) : std::string()), zmq::send_flags::none);
    } catch (const zmq::error_t& e) {
      BE_LOG_WARN("ZAP reply failed: {}", e.what());
    }
  }
}

}  // namespace birdseye::net
