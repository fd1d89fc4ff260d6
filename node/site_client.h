#pragma once
// A node's site configuration fetched from the aggregator (`birdseye-node --aggregator
// tcp://HOST:5555 --node-id zone3`, no --zone/--field): the zone zones/<node_id>.yaml and
// field.yaml of the aggregator's --site folder, the last good copy cached on the node's disk so
// that it starts while the aggregator is down, and a new revision picked up between frames.
//
//   SiteCache   the cache folder: DIR/current -> rev-<revision>/{field.yaml,zones/<id>.yaml},
//               swapped atomically (files written into a temporary folder, loaded, renamed,
//               then the `current` symlink replaced by rename), so a crash leaves the old or the
//               new revision, never a mix.
//   SiteClient  the polling client (DEALER socket, one request in flight, never blocking).
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/field/field_layout.h"
#include "core/messages/services.h"
#include "core/vision/zone.h"
#include "net/security.h"

namespace zmq {
class context_t;
class socket_t;
}  // namespace zmq

namespace birdseye::node {

struct SiteClientOptions {
  std::string endpoint;          // --site-endpoint: the aggregator's site socket, e.g. tcp://HOST:5558 (connected)
  std::string node_id;           // --node-id: asks for zones/<node_id>.yaml
  std::string cache_dir;         // --cache-dir: the last good copy is kept here
  double poll_s = 1.0;           // --site-poll: seconds between two requests (0.05..3600)
  double reply_timeout_s = 2.0;  // a request unanswered this long counts as the aggregator being down, s
  net::Curve curve;              // --secret-key, --aggregator-key: CURVE client (off: plain)
  // False with the option as typed (--site-endpoint, --node-id, --cache-dir, --site-poll) and its
  // range in *why.
  bool Check(std::string* why = nullptr) const;
};

// endpoint with its numeric port moved by offset: ("tcp://host:5555", 3) -> "tcp://host:5558";
// "" when it has no numeric port or the result is outside 1..65535.
std::string EndpointWithPortOffset(const std::string& endpoint, int offset);

// The default site endpoint for an aggregator ingest endpoint: "tcp://host:5555" ->
// "tcp://host:5558"; "" when it has no numeric port.
std::string DefaultSiteEndpoint(const std::string& ingest);

// The default cache folder: the first entry of $STATE_DIRECTORY (set by systemd's
// StateDirectory=) + "/site-<node_id>", else $HOME/.cache/birdseye/site-<node_id> (./.cache/...
// without HOME). One folder per node id, so that two node instances on one machine never
// share a cache.
std::string DefaultCacheDir(const std::string& node_id);

// A site revision loaded and checked: what the node runs.
struct SiteConfig {
  vision::Zone zone;
  field::FieldLayout layout;
  std::string revision;   // the aggregator's digest of the files
  std::string zone_path;  // where the files were loaded from (in the cache)
  std::string field_path;
};

// Loads zones/<node_id>.yaml and field.yaml from dir. Throws util::ConfigError naming the file
// as `name` + its site-relative path (e.g. "site zones/zone3.yaml") and the field.
SiteConfig LoadSiteFolder(const std::string& dir, const std::string& node_id, const std::string& revision,
                          const std::string& name);

// The node's own check of a revision that loaded (e.g. the zone's image size against the
// camera's): false with why refuses it.
using SiteAccept = std::function<bool(const SiteConfig& config, std::string* why)>;

// The cache folder. Not thread-safe; one process per folder.
class SiteCache {
 public:
  SiteCache(std::string dir, std::string node_id);
  // The cached revision, loaded; nullopt with why (no cache yet, or it does not load).
  std::optional<SiteConfig> Load(std::string* why) const;
  // Writes files (site-relative paths) as revision, loads them and, when they load and accept
  // (if given) takes them, makes them the cached revision and returns them. Throws util::ConfigError naming the site-relative file
  // ("site zones/zone3.yaml: polygon_from_camera.rotation: ...") when they do not load, or the
  // cache folder when it cannot be written, std::runtime_error with accept's why when it says
  // no; the cached revision is unchanged then.
  SiteConfig Store(const std::vector<messages::SiteFile>& files, const std::string& revision,
                   const SiteAccept& accept = {});
  const std::string& dir() const { return dir_; }

 private:
  std::string dir_;
  std::string node_id_;
};

// Counters since start.
struct SiteClientStats {
  uint64_t requests = 0;   // requests sent
  uint64_t replies = 0;    // replies received
  uint64_t timeouts = 0;   // requests that got no reply within reply_timeout_s
  uint64_t applied = 0;    // new revisions that loaded
  uint64_t refused = 0;    // new revisions that did not
  uint64_t malformed = 0;  // replies that did not decode
};

// The polling client. Poll() from the node's loop; not thread-safe.
class SiteClient {
 public:
  // Connects (the aggregator need not be up). Aborts when options fail Check.
  explicit SiteClient(const SiteClientOptions& options);
  ~SiteClient();
  SiteClient(const SiteClient&) = delete;
  SiteClient& operator=(const SiteClient&) = delete;

  // The node's check run on every new revision before it is cached and returned by Poll.
  void SetAccept(SiteAccept accept) { accept_ = std::move(accept); }
  // The cached revision to start from (source "cache"), or nullopt with why.
  std::optional<SiteConfig> LoadCache(std::string* why);
  // Sends a request when poll_s passed since the last one and takes a reply when there is one;
  // never blocks. Returns a new revision when one arrived and loaded (stored in the cache); the
  // caller swaps its pipeline to it. A revision that does not load is refused: error() names the
  // file and field and the old configuration stays.
  std::optional<SiteConfig> Poll(int64_t now_ns);
  // The caller could not use a revision it was given (the first frame's size differs from the
  // zone's) and runs camera-only: error() becomes why, that revision is not offered again, and
  // no revision is in use.
  void Refuse(const std::string& revision, const std::string& why);

  // "site" once the aggregator confirmed the revision in use, "cache" while it runs the cached
  // copy unconfirmed, "" with no configuration.
  std::string source() const;
  // The revision in use ("" none).
  const std::string& revision() const { return revision_; }
  // Why the newest revision was refused, or the aggregator's error ("no zones/zone7.yaml in
  // SITE"); "" when the newest answer was good.
  const std::string& error() const { return error_; }
  // True when the latest request got an answer within reply_timeout_s.
  bool reachable() const { return reachable_; }
  const SiteClientStats& stats() const { return stats_; }

 private:
  void Send(int64_t now_ns);
  std::optional<SiteConfig> Take(const std::string& bytes);

  SiteClientOptions options_;
  SiteCache cache_;
  SiteAccept accept_;
  std::unique_ptr<zmq::context_t> context_;
  std::unique_ptr<zmq::socket_t> socket_;
  std::string revision_, refused_revision_, error_;
  bool confirmed_ = false, reachable_ = false, in_flight_ = false;
  int64_t sent_ns_ = 0, next_ns_ = 0;
  SiteClientStats stats_;
};

}  // namespace birdseye::node
