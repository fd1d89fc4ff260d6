#pragma once
// The aggregator process around the core: ZeroMQ sockets (PULL for node frames and status and
// for robots' beliefs, ROUTER for clock pings, PUB for world state, track updates, events and
// beliefs), the fixed-rate tick, and the recorder that logs everything received and published
// to rolling MCAP segments.
#include <atomic>
#include <string>

#include "aggregator/aggregator.h"
#include "core/record/recorder.h"

namespace birdseye::aggregator {

struct AppOptions {
  std::string field_path;
  std::string listen = "tcp://*:5555";   // node ingest (PULL, bound)
  std::string publish = "tcp://*:5556";  // world state, tracks, events (PUB, bound)
  std::string clock = "tcp://*:5557";    // clock pings (ROUTER, bound)
  std::string record_dir = "recordings"; // MCAP segments go here ("": do not record)
  double rate_hz = 30;                   // world-state publication rate, Hz
  double segment_seconds = 60;           // MCAP segment length, s
  double scene_rate_hz = 5;              // foxglove.SceneUpdate rate in the log, Hz
  double run_seconds = -1;               // stop after this long (-1: until SIGINT/SIGTERM)
  double clock_warn_ms = 5;              // warn when a node's clock is further off, ms
  AggregatorOptions core;
  bool Check(std::string* why) const;
};

struct AppSummary {
  uint64_t messages = 0, malformed = 0, world_published = 0, recorded = 0, beliefs = 0;
  AggregatorStats core;
  std::vector<std::string> segments;
};

// Runs until *stop becomes true or run_seconds pass. Exit status: 0, or 2 when the field file
// or an endpoint is bad (message on stderr naming it).
int RunAggregator(const AppOptions& options, std::atomic<bool>* stop, AppSummary* summary = nullptr);

}  // namespace birdseye::aggregator
