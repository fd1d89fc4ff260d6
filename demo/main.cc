// birdseye-demo: the multi-zone demo (see demo.h). Flags -> DemoOptions -> RunDemo.
#include <cstdio>
#include <exception>

#include <CLI/CLI.hpp>

#include "core/util/tool_main.h"
#include "demo/demo.h"

int main(int argc, char** argv) {
  using namespace birdseye;
  demo::DemoOptions o;
  std::string log_level = "info";
  CLI::App app{"birdseye-demo: simulated zones -> nodes -> aggregator on loopback, scored against truth"};
  app.add_option("--out", o.out, "output folder")->capture_default_str();
  app.add_option("--seconds", o.seconds, "how long the robots drive, s")->capture_default_str();
  app.add_option("--zones", o.zones, "cameras (a grid)")->capture_default_str();
  app.add_option("--robots", o.robots, "robots")->capture_default_str();
  app.add_option("--fps", o.fps, "camera frame rate, Hz")->capture_default_str();
  app.add_option("--width", o.width, "image width, px")->capture_default_str();
  app.add_option("--height", o.height, "image height, px")->capture_default_str();
  app.add_option("--base-port", o.base_port, "first of three loopback ports (0: pick)")->capture_default_str();
  app.add_option("--bin-dir", o.bin_dir, "folder of birdseye-node and birdseye-aggregator");
  app.add_option("--viewer", o.viewer, "open the viewer on the live run: auto (when DISPLAY is set), on, off")->capture_default_str();
  app.add_option("--camera", o.camera, "ideal (global shutter, lossless) or pi (25 ms rolling shutter, 4 ms exposure, JPEG 90, gain noise)")
      ->capture_default_str();
  app.add_option("--log-level", log_level, "trace, debug, info, warn, error, off")->capture_default_str();
  return util::RunTool(app, argc, argv, "birdseye-demo", log_level, [&] { return demo::RunDemo(o); });
}
