// birdseye-demo: the multi-zone demo (see demo.h).
#include <CLI/CLI.hpp>

#include "core/util/logging.h"
#include "demo/demo.h"

int main(int argc, char** argv) {
  birdseye::demo::DemoOptions o;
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
  CLI11_PARSE(app, argc, argv);
  birdseye::util::InitLogging("warn");
  return birdseye::demo::RunDemo(o);
}
