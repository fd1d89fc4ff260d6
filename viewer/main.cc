// birdseye-viewer: the map viewer and classroom dashboard (see app.h).
#include <cstdio>
#include <exception>
#include <sstream>

#include <CLI/CLI.hpp>

#include "core/util/tool_main.h"
#include "net/security.h"
#include "viewer/app.h"

namespace {

int Main(int argc, char** argv) {
  birdseye::viewer::ViewerOptions o;
  std::string highlight, log_level = "info";
  CLI::App app{"birdseye-viewer: live map, replay and classroom dashboard"};
  app.add_option("--field", o.field_path, "field layout YAML")->required();
  app.add_option("--zone", o.zone_paths, "zone file (repeat) to draw its footprint");
  app.add_option("--subscribe", o.subscribe, "aggregator PUB endpoint (live)")->capture_default_str();
  birdseye::net::AddClientKeyFlags(&app, &o.keys);
  app.add_option("--node", o.node, "a node's PUB endpoint (birdseye-node --publish): its detections, no aggregator");
  app.add_option("--replay", o.replay, "MCAP recording (file or folder) to replay");
  app.add_option("--time", o.replay_start_s, "replay position, s from the start")->capture_default_str();
  app.add_option("--speed", o.speed, "replay speed")->capture_default_str();
  app.add_flag("--paused", o.paused, "start the replay paused");
  app.add_flag("--dashboard", o.dashboard, "projector mode: fullscreen, large labels, per-robot figures");
  app.add_option("--highlight", highlight, "robots to emphasise, comma separated");
  app.add_option("--follow", o.follow, "robot to follow");
  app.add_option("--width", o.width, "window width, px")->capture_default_str();
  app.add_option("--height", o.height, "window height, px")->capture_default_str();
  app.add_option("--trail", o.trail_seconds, "trail length, s")->capture_default_str();
  app.add_flag("!--no-panels", o.panels, "map only");
  app.add_option("--screenshot", o.screenshot, "write the window to this PNG after --frames frames, then exit");
  app.add_option("--frames", o.frames, "frames before the screenshot")->capture_default_str();
  app.add_option("--synthetic", o.synthetic_robots, "draw N made-up robots driving circles (benchmark, docs)");
  app.add_option("--synthetic-zones", o.synthetic_zones, "zones of the made-up site")->capture_default_str();
  app.add_option("--bench", o.bench_seconds, "run this many seconds, print the frame rate, exit");
  app.add_option("--camera", o.cameras, "a node's --serve endpoint for the camera panel (repeat, or comma separated)")->delimiter(',');
  app.add_option("--log-level", log_level, "trace, debug, info, warn, error, off")->capture_default_str();
  return birdseye::util::RunTool(app, argc, argv, "birdseye-viewer", log_level, [&] {
    std::stringstream s(highlight);
    for (std::string name; std::getline(s, name, ',');) {
      if (!name.empty()) o.highlight.insert(name);
    }
    return birdseye::viewer::RunViewer(o);
  });
}

}  // namespace

int main(int argc, char** argv) { return Main(argc, argv); }
