#pragma once
// The viewer's options as the user gives them on the command line, checked once at start-up.
// Plain data: the window, the feed and the drawing read what they need from it.
#include <set>
#include <string>
#include <vector>

#include "net/security.h"

namespace birdseye::viewer {

struct ViewerOptions {
  std::string field_path;                           // --field: field layout YAML (required)
  std::vector<std::string> zone_paths;              // --zone: zone files, for footprints
  std::string subscribe = "tcp://127.0.0.1:5556";   // --subscribe: aggregator PUB endpoint (live)
  std::string node;                                 // --node: a node's PUB (birdseye-node --publish): its raw detections, no aggregator
  std::string replay;                               // --replay: MCAP file or folder: replay instead of live
  double replay_start_s = 0;                        // --time: replay position, s from the recording's start
  double speed = 1.0;                               // --speed: replay speed, recording s per wall s
  bool paused = false;                              // --paused: start the replay paused
  bool dashboard = false;                           // --dashboard: projector mode: fullscreen, large labels, no panels
  std::set<std::string> highlight;                  // --highlight: robots to emphasise
  int width = 1280, height = 720;                   // --width, --height: window, px
  double trail_seconds = 10;                        // --trail: trail length, s
  bool panels = true;                               // --no-panels clears it: map only
  std::string screenshot;                           // --screenshot: write the window to this PNG after `frames` frames, then exit
  int frames = 10;                                  // --frames: frames drawn before the screenshot
  std::string follow;                               // --follow: robot to follow from the start
  int synthetic_robots = 0;                         // --synthetic: > 0: this many robots driving circles, no input (benchmark, docs)
  int synthetic_zones = 6;                          // --synthetic-zones: with synthetic robots, zones in a grid
  double bench_seconds = 0;                         // --bench: > 0: run this long after the trails fill, print the frame rate, exit
  std::vector<std::string> cameras;                 // --camera: nodes' camera services (birdseye-node --serve), tcp://HOST:PORT, for the camera panel
  net::ClientKeyFiles keys;                         // --secret-key (a viewer's), --aggregator-key: CURVE to a keyed aggregator ("": off)

  // Accepted ranges: --width 200..16384 and --height 150..16384 px, --speed 0.01..100, --time
  // >= 0 s, --trail 0..3600 s, --frames 1..100000, --synthetic 0..10000, --synthetic-zones
  // 1..64, --bench 0..3600 s, --camera tcp://HOST:PORT; at most one of --replay, --node and
  // --synthetic. False with *why
  // naming the option (as typed) and its range.
  bool Check(std::string* why) const;
};

// The effective options on one line ("field=... feed=... window=1280x720 ..."), echoed at
// start-up.
std::string ToString(const ViewerOptions& options);

}  // namespace birdseye::viewer
