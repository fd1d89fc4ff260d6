#pragma once
// birdseye-demo: a simulated polygon of overlapping zones, each its own birdseye-node process
// rendering its camera's frames of one shared world, all publishing to one birdseye-aggregator
// over ZeroMQ on loopback. Detection really runs on the rendered frames. Prints a live status
// line, then per-robot accuracy against the simulator's truth, hand-overs, duplicate tracks and
// the MCAP log path; writes DIR/summary.json. This file runs the processes; demo/scoring.h
// scores what they publish.
#include <string>

#include "sim/renderer.h"

namespace birdseye::demo {

struct DemoOptions {
  std::string out = "out/demo";  // output folder (world, zones, logs, summary.json); log/ in it is replaced
  double seconds = 40;     // simulated (and wall) time robots drive, s
  int zones = 6;           // cameras, laid out in a grid (6: 3 x 2)
  int robots = 3;          // robots driving, each on its own lane
  double fps = 10;         // camera frame rate, Hz
  int width = 960;         // camera image width, px
  int height = 540;        // camera image height, px
  int base_port = 0;       // first of three loopback ports (0: pick free ones)
  std::string bin_dir;     // where birdseye-node and birdseye-aggregator are ("": beside this program in the build tree or installed)
  std::string viewer = "auto";  // open birdseye-viewer on the live run: auto (when DISPLAY is set), on, off
  std::string camera = "ideal";  // ideal (global shutter, no exposure time, lossless) or pi (ApplyPiCamera: rolling shutter, exposure, JPEG, gain noise)
  // False with *why naming the option as typed (--seconds, ...) and its accepted range.
  bool Check(std::string* why) const;
};

// The Pi-like camera of `--camera pi` applied to a world: 25 ms rolling-shutter readout (also in
// the cameras' readout_time, so the zone files tell the nodes), 4 ms exposure (8 instants a row), JPEG quality 90,
// gain 2 noise (read 0.7, full well 4500 e-) and mild vignetting (0.3).
void ApplyPiCamera(double* readout_time_s, sim::RenderOptions* render);

// The options on one line, "out=... seconds=... zones=...", names as the flags without dashes.
std::string ToString(const DemoOptions& options);

// Checks the options (printing "birdseye-demo: error: WHY"), echoes them at info level, then
// runs the demo. Exit status 0 when the run completed; 1 when the demo's own checks failed
// (duplicates, missing zones); 2 for bad options or missing programs. Throws std::runtime_error
// when a program cannot be started (after stopping the ones it started).
int RunDemo(const DemoOptions& options);

}  // namespace birdseye::demo
