#pragma once
// The site folder served to the nodes (`birdseye-aggregator --site DIR`): DIR holds field.yaml
// and zones/<node_id>.yaml. A node asks for its files with a SiteRequest (node id, the revision
// it runs) and gets a SiteReply: its zone and the field (site-relative paths), or `unchanged`,
// or an error. Every file is loaded (vision::LoadZone, field::LoadFieldLayout) before it is
// served; a file that does not load is refused and its last good version stays served.
//
// SiteFolder is the pure part (files, digests, replies; the clock is passed in); SiteServer puts
// it behind a bound ROUTER socket that the aggregator's poll loop drives.
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "aggregator/ingest_router.h"  // Sender
#include "core/messages/messages.h"
#include "core/messages/services.h"
#include "net/security.h"

namespace zmq {
class context_t;
class socket_t;
}  // namespace zmq

namespace birdseye::aggregator {

struct SiteServerOptions {
  std::string dir;             // --site: the site folder (field.yaml, zones/<node_id>.yaml); "" serves none
  std::string endpoint;        // --site-endpoint: SiteRequest socket (ROUTER, bound); "" = the --listen port + 3
  double scan_period_s = 1.0;  // seconds between two checks of the folder (0.05..60)
  // Who sent a request (the receive loop's own rule: the ZAP User-Id, marked revoked when its key
  // left --authorized or was replaced); empty: net::UserIdOf alone.
  std::function<Sender(const zmq::message_t&)> sender_of;
  net::Curve curve;            // the aggregator's --secret-key (server; off: anyone may ask for any zone)
  // False with the option as typed (--site, --site-endpoint) and what was expected in *why.
  bool Check(std::string* why = nullptr) const;
};

// The default site endpoint for an ingest endpoint: "tcp://*:5555" -> "tcp://*:5558"; "" when the
// endpoint has no numeric port (or the port + 3 is past 65535).
std::string DefaultSiteEndpoint(const std::string& listen);

// The site's files as last checked. Not thread-safe.
class SiteFolder {
 public:
  explicit SiteFolder(std::string dir);

  // Reads field.yaml and zones/*.yaml again. A file whose content (digest) changed since the
  // last check is loaded: good content becomes the served version; bad content is refused (the
  // last good version stays served) with one kConfigRefused event at now_ns (subject the
  // site-relative path, detail the loader's message naming the file and field), logged at warn,
  // once per bad content. A zone file deleted from the folder is no longer served; a missing
  // field.yaml is refused like bad content. Returns the events.
  std::vector<messages::Event> Scan(int64_t now_ns);

  // The reply to one request: the node's zone and the field with the revision, `unchanged` (no
  // files) when have_revision is that revision, or (no revision, no files) an error naming the
  // missing or never-good file ("no zones/zone7.yaml in DIR"). With files or `unchanged`, error
  // holds the refusal of a newer content of one of them ("" none): the last good is served.
  messages::SiteReply Answer(const messages::SiteRequest& request) const;

  // The revision node_id would be served: a digest over the served field and zone; "" when the
  // site has no good zone or field for it.
  std::string Revision(const std::string& node_id) const;

  // The served field.yaml's content ("" before one loaded) and how often it changed (1 after
  // the first good load).
  const std::string& field_content() const;
  uint64_t field_changes() const { return field_changes_; }
  const std::string& dir() const { return dir_; }

 private:
  struct Entry {
    std::string good;           // served content ("" until one loaded)
    bool has_good = false;
    std::string seen_digest;    // digest of the content last checked (good or refused)
    std::string error;          // why the content last checked was refused ("" when it loaded)
  };
  // Checks one file (site-relative path); appends an event when its new content is refused.
  void Check(const std::string& relative, int64_t now_ns, std::vector<messages::Event>* events);

  std::string dir_;
  std::map<std::string, Entry> files_;  // site-relative path -> state
  uint64_t field_changes_ = 0;
};

// Counters since start.
struct SiteServerStats {
  uint64_t requests = 0;   // requests answered (malformed ones included)
  uint64_t malformed = 0;  // of those: not a SiteRequest (answered with an error) or not taken apart
  uint64_t served = 0;     // replies carrying files
  uint64_t unchanged = 0;  // replies saying unchanged
  uint64_t refused = 0;    // file contents refused (config_refused events)
  uint64_t denied = 0;     // requests refused (keys on): a node key asking for another node's zone, or not a node key
};

// SiteFolder behind a bound ROUTER socket; answers REQ and DEALER clients alike (the reply
// carries the request's envelope back). Driven by one thread (the aggregator's loop).
class SiteServer {
 public:
  // Binds options.endpoint (its default filled from listen) and checks the folder once at now_ns
  // (initial_events() holds what that check refused); throws util::ConfigError naming --site
  // or --site-endpoint when the folder is missing or the endpoint cannot be bound.
  SiteServer(zmq::context_t* context, const SiteServerOptions& options, const std::string& listen, int64_t now_ns);
  ~SiteServer();
  SiteServer(const SiteServer&) = delete;
  SiteServer& operator=(const SiteServer&) = delete;

  // The socket, for zmq::poll (ZMQ_POLLIN: call HandleRequests).
  zmq::socket_t& socket();
  // Answers every request waiting, without blocking. Never throws on bad input.
  void HandleRequests();
  // Checks the folder when scan_period_s passed since the last check; returns its events.
  std::vector<messages::Event> Tick(int64_t now_ns);

  // The events of the first check (files refused at start); the caller emits them.
  const std::vector<messages::Event>& initial_events() const { return initial_events_; }
  const SiteFolder& folder() const { return folder_; }
  const SiteServerStats& stats() const { return stats_; }
  // The bound endpoint (the port filled in for "tcp://HOST:*").
  const std::string& endpoint() const { return endpoint_; }

 private:
  SiteServerOptions options_;
  std::string endpoint_;
  SiteFolder folder_;
  std::unique_ptr<zmq::socket_t> socket_;
  int64_t next_scan_ns_ = 0;
  std::vector<messages::Event> initial_events_;
  SiteServerStats stats_;
};

}  // namespace birdseye::aggregator
