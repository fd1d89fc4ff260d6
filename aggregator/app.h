#pragma once
// The aggregator process around the core: ZeroMQ sockets (PULL for node frames and status and
// for robots' beliefs, ROUTER for clock pings, PUB for world state, track updates, events and
// beliefs), the fixed-rate tick, and the recorder that logs everything received and published
// to rolling MCAP segments. The loop only moves bytes and reads the clock; what happens to a
// message is aggregator/ingest_router.h's.
#include <atomic>
#include <string>
#include <vector>

#include "aggregator/aggregator.h"
#include "aggregator/ingest_router.h"
#include "aggregator/site_server.h"
#include "core/record/mcap.h"
#include "core/record/recorder.h"

namespace birdseye::aggregator {

struct AppOptions {
  std::string field_path;                // field layout YAML (required without --site; with it: DIR/field.yaml)
  std::string listen = "tcp://*:5555";   // node ingest (PULL, bound)
  std::string publish = "tcp://*:5556";  // world state, tracks, events (PUB, bound)
  std::string clock = "tcp://*:5557";    // clock pings (ROUTER, bound)
  std::string record_dir = "recordings"; // MCAP segments go here ("": do not record)
  double rate_hz = 30;                   // world-state publication rate, Hz
  double segment_seconds = 60;           // MCAP segment length, s
  record::Compression compression = record::Compression::kZstd;  // --compression of MCAP chunks
  int record_keep = 0;                   // --keep: at most this many segments, the open one included (0: all)
  uint64_t record_max_bytes = 0;         // --max-bytes: segments in all, bytes (0: no limit)
  uint64_t record_buffer_bytes = uint64_t{64} << 20;  // --record-buffer: messages held while writes fail, B (64 MiB)
  double run_seconds = -1;               // stop after this long, s (<= 0: until SIGINT/SIGTERM)
  std::string metrics;                   // Prometheus GET /metrics address, e.g. tcp://*:9109 ("": off)
  std::string secret_key;                // --secret-key: CURVE secret key file; with --authorized, every bound socket is CURVE ("": off)
  std::string authorized;                // --authorized: folder of nodes/, robots/, viewers/ *.public (net/authorizer.h)
  SiteServerOptions site;                // --site, --site-endpoint: the site folder served to nodes (dir "": none)
  IngestRouterOptions router;            // /map scene rate, clock warning
  AggregatorOptions core;                // fusion settings
  // True when every option (and router's, core's) is in range; otherwise false with *why
  // naming the option (--field, --rate, ...) and its accepted range.
  bool Check(std::string* why) const;
};

struct AppSummary {
  IngestSummary ingest;               // the router's counters at the end
  std::vector<std::string> segments;  // MCAP segments written
  record::RecorderFaults recording_faults;  // write errors, drops and outages of the recording
  uint64_t auth_denied = 0;           // CURVE handshakes denied (keys on): unknown keys
};

// The effective options as one "birdseye-aggregator: option=value ..." line, for the start-up
// echo.
std::string DescribeAppOptions(const AppOptions& options);

// Runs until *stop becomes true or run_seconds pass. Exit status: 0, or 2 when an option, the
// field file or an endpoint is bad (message on stderr naming it).
int RunAggregator(const AppOptions& options, std::atomic<bool>* stop, AppSummary* summary = nullptr);

}  // namespace birdseye::aggregator
