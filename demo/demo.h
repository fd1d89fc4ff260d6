#pragma once
// birdseye-demo: a simulated polygon of overlapping zones, each its own birdseye-node process
// rendering its camera's frames of one shared world, all publishing to one birdseye-aggregator
// over ZeroMQ on loopback. Detection really runs on the rendered frames. Prints a live status
// line, then per-robot accuracy against the simulator's truth, hand-overs, duplicate tracks and
// the MCAP log path; writes DIR/summary.json.
#include <string>

namespace birdseye::demo {

struct DemoOptions {
  std::string out = "out/demo";
  double seconds = 40;     // simulated (and wall) time robots drive, s
  int zones = 6;           // cameras, laid out in a grid (6: 3 x 2)
  int robots = 3;
  double fps = 10;         // camera frame rate, Hz
  int width = 960, height = 540;
  int base_port = 0;       // first of three loopback ports (0: pick free ones)
  std::string bin_dir;     // where birdseye-node and birdseye-aggregator are ("": next to this program, then PATH)
  std::string viewer = "auto";  // open birdseye-viewer on the live run: auto (when DISPLAY is set), on, off
  bool Check(std::string* why) const;
};

// Exit status 0 when the run completed; 1 when the demo's own checks failed (duplicates,
// missing zones); 2 for bad options or missing programs.
int RunDemo(const DemoOptions& options);

}  // namespace birdseye::demo
