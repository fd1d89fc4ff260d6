// birdseye-aggregator: fuses every zone node's frames into one track per robot, publishes the
// world state, and records everything to rolling MCAP segments.
#include <cstdio>

#include <CLI/CLI.hpp>

#include "aggregator/aggregator_flags.h"
#include "aggregator/app.h"
#include "core/record/recording_flags.h"
#include "core/util/service.h"
#include "core/util/tool_main.h"

int main(int argc, char** argv) {
  using namespace birdseye;
  aggregator::AppOptions o;
  std::string log_level = "info";
  CLI::App app{"birdseye-aggregator: zones to one world"};
  app.add_option("--field", o.field_path, "field layout YAML (default with --site: DIR/field.yaml, read at start)");
  app.add_option("--site", o.site.dir, "site folder served to nodes: field.yaml, zones/NODE_ID.yaml (checked every second)");
  app.add_option("--site-endpoint", o.site.endpoint, "site requests from nodes, bound (default: --listen port + 3)");
  app.add_option("--listen", o.listen, "node ingest endpoint (bound)")->capture_default_str();
  app.add_option("--publish", o.publish, "world state endpoint (bound)")->capture_default_str();
  app.add_option("--clock", o.clock, "clock ping endpoint (bound)")->capture_default_str();
  app.add_option("--record", o.record_dir, "folder for MCAP segments (\"\": off)")->capture_default_str();
  app.add_option("--rate", o.rate_hz, "world-state rate, Hz")->capture_default_str();
  app.add_option("--segment-seconds", o.segment_seconds, "MCAP segment length, s")->capture_default_str();
  record::AddCompressionFlag(&app, &o.compression);
  record::AddRetentionFlags(&app, &o.record_keep, &o.record_max_bytes);
  record::AddRecordBufferFlag(&app, &o.record_buffer_bytes);
  app.add_option("--seconds", o.run_seconds, "stop after this long, s (-1: until a signal)")->capture_default_str();
  app.add_option("--metrics", o.metrics, "serve Prometheus metrics (HTTP GET /metrics) on tcp://*:9109, tcp://HOST:PORT or PORT (\"\": off)")
      ->capture_default_str();
  app.add_option("--secret-key", o.secret_key, "CURVE secret key file (mode 0600): every bound socket admits only --authorized keys (docs/security.md)");
  app.add_option("--authorized", o.authorized, "folder of nodes/NODE_ID.public, robots/ROBOT.public, viewers/NAME.public (rescanned on change)");
  app.add_option("--scene-rate", o.router.scene_rate_hz, "/map scene rate in the log, Hz")->capture_default_str();
  app.add_option("--clock-warn", o.router.clock_warn_ms, "warn when a node's clock is further off, ms")->capture_default_str();
  const aggregator::AggregatorFlags fusion_flags(&app, &o.core);
  aggregator::AddLimitFlags(&app, &o.router.limits);
  app.add_option("--log-level", log_level, "trace, debug, info, warn, error, off")->capture_default_str();
  return util::RunTool(app, argc, argv, "birdseye-aggregator", log_level, [&] {
    fusion_flags.ApplyFile();
    util::InstallStopSignals();
    return aggregator::RunAggregator(o, util::StopFlag());
  });
}
