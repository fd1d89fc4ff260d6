// birdseye-node: one zone's camera to robot poses in polygon coordinates.
#include <cstdio>
#include <stdexcept>
#include <string>

#include <CLI/CLI.hpp>

#include "core/util/tool_main.h"
#include "node/node_run.h"

namespace {

int Main(int argc, char** argv) {
  using namespace birdseye;
  node::NodeOptions o;
  std::string log_level = "info", mapping = "ray";
  auto& det = o.pipeline.detector;
  CLI::App app{"birdseye-node: detect tags on a zone's frames and map robots into the polygon frame"};
  app.add_option("--zone", o.zone_path, "zone file (birdseye-calib zone); without --zone and --field both come from the aggregator's site (--aggregator, --node-id), or with --serve alone the node serves its camera only");
  app.add_option("--field", o.field_path, "field layout YAML (with --zone)");
  app.add_option("--source", o.source, "images:DIR | video:PATH | camera:/dev/videoN[?width=&height=&fps=&exposure=] | gst:PIPELINE | sim:SCENE.yaml[?frames=N&live=1&start=NS&zone=NAME]")->required();
  app.add_option("--output", o.output, "jsonl:FILE (jsonl:- for standard output; empty: none)")->capture_default_str();
  app.add_option("--output-max-bytes", o.output_max_bytes, "rotate jsonl:FILE into FILE.NNNN.jsonl of at most SIZE bytes (500M = 500e6, 1GiB; 0: one file)")
      ->transform(CLI::AsSizeValue(true))
      ->capture_default_str();
  app.add_option("--output-keep", o.output_keep, "keep the newest N rotated files, the open one included (0: all)")->capture_default_str();
  app.add_option("--aggregator", o.aggregator, "aggregator ingest endpoint, e.g. tcp://127.0.0.1:5555");
  app.add_option("--clock-endpoint", o.clock_endpoint, "aggregator clock endpoint (default: ingest port + 2)");
  app.add_option("--node-id", o.node_id, "node name on the wire (default: the zone's name; required without --zone, the site's zones/NODE_ID.yaml; camera-only: the host name)");
  app.add_option("--site-endpoint", o.site_endpoint, "the aggregator's site endpoint, without --zone/--field (default: --aggregator port + 3)");
  app.add_option("--cache-dir", o.cache_dir, "last good site configuration (default: $STATE_DIRECTORY/site-NODE_ID, else ~/.cache/birdseye/site-NODE_ID)");
  net::AddClientKeyFlags(&app, &o.keys);
  app.add_option("--site-poll", o.site_poll_s, "seconds between two site requests (0.05..3600)")->capture_default_str();
  app.add_option("--publish", o.publish, "also publish zone frames here for viewers (PUB, bound), e.g. tcp://*:5560");
  app.add_option("--serve", o.serve.endpoint, "serve raw frames (PNG) and the zone files here (REP), and a preview at the port + 1 (PUB), e.g. tcp://*:5560");
  app.add_option("--preview-fps", o.serve.preview_fps, "most preview frames a second while someone subscribes, Hz (0..2]")->capture_default_str();
  app.add_option("--preview-width", o.serve.preview_width, "preview image width, px (16..4096)")->capture_default_str();
  app.add_option("--queue-limit", o.queue_limit, "messages waiting for the aggregator before the oldest is dropped (1..100000)")->capture_default_str();
  app.add_option("--ping-period", o.ping_period_s, "seconds between clock pings to the aggregator (0.01..60)")->capture_default_str();
  app.add_option("--clock-window", o.clock_window, "clock pings kept for the clock offset (1..4096)")->capture_default_str();
  app.add_option("--clock-best", o.clock_best, "fraction of those pings, least round trip first, whose offsets are averaged ((0, 1])")->capture_default_str();
  app.add_flag("--realtime", o.realtime, "pace file and sim sources at their frame rate, stamped with wall time");
  app.add_option("--max-frames", o.max_frames, "stop after this many frames (-1: all)")->capture_default_str();
  app.add_option("--mapping", mapping, "ray (tag height aware) or homography (the published floor homography)")->capture_default_str();
  app.add_option("--decimate", det.decimate, "libapriltag quad_decimate (1..16)")->capture_default_str();
  app.add_option("--threads", det.threads, "libapriltag threads (1..64)")->capture_default_str();
  app.add_option("--blur", det.blur_sigma, "libapriltag quad_sigma, px (0..10)")->capture_default_str();
  app.add_option("--max-hamming", det.max_hamming, "bits corrected and accepted (0..2)")->capture_default_str();
  app.add_option("--min-margin", det.min_decision_margin, "least decision margin accepted (0..255)")->capture_default_str();
  app.add_option("--refine", o.pipeline.refiner.enabled, "refine corners on undistorted edges (true/false)")->capture_default_str();
  app.add_option("--corner-sigma", o.pipeline.mapper.corner_sigma_px, "corner noise for covariances, px (0..10)")->capture_default_str();
  app.add_option("--stall-timeout", o.stall.stall_timeout_s, "no frame for this long: warn and stop feeding the systemd watchdog, s (0.1..3600)")->capture_default_str();
  app.add_option("--readout-time", o.pipeline.timing.readout_time_s, "rolling-shutter readout, first row's exposure start to the last row's, s (0..1; 0: global shutter; default: the zone camera's readout_time)");
  app.add_option("--exposure-time", o.pipeline.timing.exposure_time_s, "exposure assumed when the source reports none, s (0..1; 0: not known)")->capture_default_str();
  app.add_option("--file-fps", o.source_options.file_fps, "frame rate of images: timestamps, Hz (0.01..10000)")->capture_default_str();
  app.add_option("--drift-rate", o.drift.rate_hz, "camera-moved check: frames a second whose floor tags are refined and pooled, Hz (0: off; 0..100)")->capture_default_str();
  app.add_option("--drift-window", o.drift.window_s, "camera-moved check: floor-tag corners pooled over this long, s (0.1..3600)")->capture_default_str();
  app.add_option("--drift-min-tags", o.drift.min_tags, "camera-moved check: fewest pooled tags for a drift figure (1..1000)")->capture_default_str();
  app.add_option("--moved-threshold", o.drift.threshold_mm, "floor drift past which --auto-reregister adopts the live pose, mm (as the aggregator's)")->capture_default_str();
  app.add_flag("--auto-reregister", o.drift.auto_reregister,
               "adopt the live pose when the floor drift passes --moved-threshold and the pose is well determined (>= --drift-min-tags tags, "
               "live RMS < 0.5 px, a steady window); the zone file on disk is not rewritten");
  app.add_option("--log-level", log_level, "trace, debug, info, warn, error, off")->capture_default_str();
  app.footer(
      "Exit status: 0 done (a file or sim: source read to its end, --max-frames, or a stop requested); 2 bad options, "
      "configuration or start-up; 3 done, but some frames were unreadable; 4 a live source (camera:, gst:) ended "
      "(\"source ended\"), so that systemd's Restart=on-failure starts the node again.");
  return util::RunTool(app, argc, argv, "birdseye-node", log_level, [&] {
    const auto mode = vision::ParseMappingMode(mapping);
    if (!mode) throw std::invalid_argument("--mapping: expected ray or homography, got '" + mapping + "'");
    o.pipeline.mapper.mode = *mode;
    // Run checks the options (NodeOptions::Check) and reports the first bad one.
    util::InstallStopSignals();
    return node::Run(o);
  });
}

}  // namespace

int main(int argc, char** argv) { return Main(argc, argv); }
