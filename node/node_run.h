#pragma once
// The zone node's run loop: source -> ZonePipeline::Feed -> output. main() parses flags into
// NodeOptions and calls Run().
#include <cstdint>
#include <string>

#include "core/pipeline/zone_pipeline.h"
#include "node/source.h"

namespace birdseye::node {

struct NodeOptions {
  std::string zone_path;   // zone file from birdseye-calib zone
  std::string field_path;  // field layout
  std::string source;      // see source.h
  std::string output = "jsonl:-";  // jsonl:FILE ("-": stdout)
  int64_t max_frames = -1;         // stop after this many frames (-1: until the source ends)
  std::string aggregator;          // aggregator ingest endpoint, e.g. tcp://127.0.0.1:5555 ("": none)
  std::string clock_endpoint;      // aggregator clock endpoint ("": the ingest port + 2)
  std::string node_id;             // name on the wire ("": the zone's name)
  bool realtime = false;           // pace file and sim sources at their frame times, stamp wall time
  std::string publish;             // also publish zone frames on a PUB socket bound here (viewers), "" none
  pipeline::ZonePipelineOptions pipeline;
  SourceOptions source_options;
};

// Figures of one run, also logged at the end.
struct NodeSummary {
  uint64_t frames = 0;       // frames processed
  uint64_t bad_frames = 0;   // unreadable inputs, skipped
  uint64_t detections = 0;   // robot detections written
  uint64_t dropped = 0;      // live frames dropped by the latest-frame policy
  double seconds = 0;        // wall time of the loop
  uint64_t link_dropped = 0; // messages dropped because the aggregator was slow or absent
};

// Exit status: 0 success; 2 bad configuration or input at start-up (message on stderr naming the
// file and field); 3 the run finished but some inputs were unreadable.
int Run(const NodeOptions& options, NodeSummary* summary = nullptr);

}  // namespace birdseye::node
