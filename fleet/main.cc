// birdseye-fleet: the state of every node of a site from the aggregator's PUB socket, for a
// person (the table, --watch) and for cron and monitoring (the exit status, --json). Flags ->
// StatusOptions -> RunStatus (fleet/status_command.h).
#include <CLI/CLI.hpp>

#include "core/util/tool_main.h"
#include "fleet/status_command.h"

int main(int argc, char** argv) {
  using namespace birdseye;
  fleet::StatusOptions o;
  std::string log_level = "warn";
  CLI::App app{"birdseye-fleet: every node's health as the aggregator hears it"};
  app.require_subcommand(1);
  auto* status = app.add_subcommand(
      "status",
      "one line per node (version, uptime, fps, CPU temperature, clock offset, calibration, drift, config, camera, last seen); "
      "exit 0 all well, 1 a node stale, moved, on another version than the aggregator, with a config error or a camera "
      "not ok, 2 nothing heard from the aggregator");
  status->add_option("--aggregator", o.aggregator, "the aggregator's publish endpoint (its --publish)")->capture_default_str();
  status->add_option("--listen", o.listen_s, "seconds to listen before judging (nodes report once a second)")->capture_default_str();
  status->add_flag("--json", o.json, "print one JSON object (nodes and verdict) instead of the table");
  status->add_flag("--watch", o.watch, "redraw every --interval s until Ctrl-C (exits 0)");
  status->add_option("--interval", o.interval_s, "with --watch: seconds between redraws")->capture_default_str();
  status->add_option("--stale-after", o.verdict.stale_after_s, "a node without a status for longer is stale, s")
      ->capture_default_str();
  status->add_option("--moved-threshold", o.verdict.moved_threshold_mm, "a floor drift past this is a moved camera, mm")
      ->capture_default_str();
  net::AddClientKeyFlags(status, &o.keys);
  app.add_option("--log-level", log_level, "trace, debug, info, warn, error, off")->capture_default_str();
  return util::RunTool(app, argc, argv, "birdseye-fleet", log_level, [&] { return fleet::RunStatus(o); });
}
