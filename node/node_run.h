#pragma once
// The zone node's run loop: source -> ZonePipeline::Feed -> output. main() parses flags into
// NodeOptions and calls Run().
#include <cstdint>
#include <string>

#include "core/pipeline/zone_pipeline.h"
#include "core/util/service.h"
#include "net/security.h"
#include "node/aggregator_link.h"
#include "node/camera_server.h"
#include "node/drift_monitor.h"
#include "node/site_client.h"
#include "node/source.h"

namespace birdseye::node {

struct NodeOptions {
  std::string zone_path;           // --zone: zone file from birdseye-calib zone ("" with --field "": from the aggregator's site, or camera-only with --serve)
  std::string field_path;          // --field: field layout YAML ("" with --zone "": as --zone)
  std::string source;              // --source: see source.h (required)
  std::string output = "jsonl:-";  // --output: jsonl:FILE ("-": stdout; "": none)
  uint64_t output_max_bytes = 0;   // --output-max-bytes: rotate FILE past this many bytes (0: never; jsonl_writer.h)
  int output_keep = 0;             // --output-keep: rotated files kept, the open one included (0: all)
  int64_t max_frames = -1;         // --max-frames: stop after this many frames (-1: until the source ends)
  std::string aggregator;          // --aggregator: aggregator ingest endpoint, e.g. tcp://127.0.0.1:5555 ("": none)
  std::string clock_endpoint;      // --clock-endpoint: aggregator clock endpoint ("": the ingest port + 2)
  std::string node_id;             // --node-id: name on the wire ("": the zone's name)
  bool realtime = false;           // --realtime: pace file and sim sources at their frame times, stamp wall time
  std::string publish;             // --publish: also publish zone frames on a PUB socket bound here (viewers), "" none
  size_t queue_limit = 64;         // --queue-limit: messages waiting for the aggregator before the oldest is dropped
  double ping_period_s = 0.05;     // --ping-period: seconds between clock pings to the aggregator
  int clock_window = 1200;         // --clock-window: pings kept for the clock offset (60 s at 20 Hz)
  double clock_best = 0.25;        // --clock-best: fraction of them, least delay first, averaged (clock_estimator.h)
  std::string site_endpoint;       // --site-endpoint: the aggregator's site socket without --zone/--field ("": the --aggregator port + 3)
  std::string cache_dir;           // --cache-dir: the last good site configuration ("": site_client.h's DefaultCacheDir)
  double site_poll_s = 1.0;        // --site-poll: seconds between two site requests (0.05..3600)
  net::ClientKeyFiles keys;        // --secret-key, --aggregator-key: CURVE to the aggregator (ingest, clock, site; "": off)
  pipeline::ZonePipelineOptions pipeline;  // --decimate, --threads, --blur, --max-hamming, --min-margin, --refine, --corner-sigma, --mapping, --readout-time, --exposure-time
  SourceOptions source_options;            // --file-fps
  util::StallWatchOptions stall;           // --stall-timeout: no frame for this long stops the systemd watchdog pings
  DriftOptions drift;                      // --drift-rate, --drift-window, --drift-min-tags, --moved-threshold, --auto-reregister
  CameraServerOptions serve;               // --serve ("": off), --preview-fps, --preview-width (endpoint and preview only; the rest from the node)

  // False with the first bad option (as typed on the command line) and its accepted range in *why.
  bool Check(std::string* why = nullptr) const;
};

// The link options for these node options: the clock endpoint defaults to the ingest port + 2,
// the node id to `zone_name`.
LinkOptions MakeLinkOptions(const NodeOptions& options, const std::string& zone_name);

// True when the node fetches its zone and field from the aggregator (no --zone, no --field).
bool UsesSite(const NodeOptions& options);
// The site client's options for these node options (defaults filled in).
SiteClientOptions MakeSiteClientOptions(const NodeOptions& options);
// True for the live sources' specs (camera:, gst:), whose end is a failure (exit status 4).
bool IsLiveSourceSpec(const std::string& spec);

// The aggregator's clock endpoint for an ingest endpoint: "tcp://host:5555" -> "tcp://host:5557";
// "" when the endpoint has no numeric port.
std::string DefaultClockEndpoint(const std::string& ingest);

// The options as one line of "name=value" pairs under their flag names, for the start-up log.
std::string ToString(const NodeOptions& options);

// Figures of one run, also logged at the end.
struct NodeSummary {
  uint64_t frames = 0;       // frames processed
  uint64_t bad_frames = 0;   // unreadable inputs, skipped
  uint64_t detections = 0;   // robot detections written
  uint64_t dropped = 0;      // live frames dropped by the latest-frame policy
  double seconds = 0;        // wall time of the loop
  uint64_t link_dropped = 0; // messages dropped because the aggregator was slow or absent
};

// Camera-only: with --serve and none of --zone, --field, --aggregator (with --aggregator the node
// waits for its zone from the site instead, serving meanwhile), the node opens its source and serves
// frames and previews but runs no pipeline and sends no zone frames (a freshly mounted camera,
// calibrated over the network with birdseye-calib zone --node).
bool CameraOnly(const NodeOptions& options);

// Checks the options, loads the zone and field, opens source, output and link, echoes the
// effective options once at info level, then feeds every frame through the pipeline until the
// source ends, max_frames, or util::StopRequested() (SIGINT/SIGTERM after InstallStopSignals).
// Without --zone/--field (UsesSite) the zone and field come from the aggregator's site
// (site_client.h): the cached copy at start, a new revision swapped in between frames; with
// neither a cache nor an answer yet the node runs camera-only (frames read, no pipeline) and
// keeps asking.
// Under systemd (util::ServiceNotifier): READY=1 once the source is open and the link is up,
// STATUS= once a second, STOPPING=1 when the loop ends, and WATCHDOG=1 pings from a heartbeat
// thread only while frames keep arriving: no frame for longer than --stall-timeout (a silent
// camera, a hung loop) logs one warning and stops the pings, so systemd restarts the node.
// Exit status: 0 success (a file or sim: source read to its end, --max-frames reached, or a stop
// requested); 2 bad options, configuration or input at start-up (message on stderr,
// "birdseye-node: error: ...", naming the option or the file and field); 3 the run finished but
// some inputs were unreadable (counted in NodeStatus.bad_frames and the final summary; logged
// the first time, then at most once per 10 s with the count skipped since); 4 a live source
// (camera:, gst:) ended ("source ended": reopen=0, or a pipeline's end of stream), so that
// systemd's Restart=on-failure starts the node again.
int Run(const NodeOptions& options, NodeSummary* summary = nullptr);

}  // namespace birdseye::node
