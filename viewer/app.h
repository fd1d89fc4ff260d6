#pragma once
// birdseye-viewer: a GLFW window with Dear ImGui drawing the map and panels, fed live from the
// aggregator's PUB socket or from a recording (timeline, play/pause/speed/step). Headless use:
// --screenshot FILE after --frames N, under Xvfb with Mesa.
#include <set>
#include <string>
#include <vector>

namespace birdseye::viewer {

struct ViewerOptions {
  std::string field_path;
  std::vector<std::string> zone_paths;    // zone files, for footprints
  std::string subscribe = "tcp://127.0.0.1:5556";  // aggregator PUB (live)
  std::string node;                       // a node's PUB (birdseye-node --publish): its raw detections, no aggregator
  std::string replay;                     // MCAP file or folder: replay instead of live
  double replay_start_s = 0;              // replay position, s from the recording's start
  double speed = 1.0;                     // replay speed
  bool paused = false;                    // start paused (replay)
  bool dashboard = false;                 // projector mode: fullscreen, large labels, no panels
  std::set<std::string> highlight;        // robots to emphasise
  int width = 1280, height = 720;         // window, px
  double trail_seconds = 10;
  bool panels = true;
  std::string screenshot;                 // write the window to this PNG after `frames` frames, then exit
  int frames = 10;
  std::string follow;                     // robot to follow from the start
  int synthetic_robots = 0;               // > 0: draw this many robots driving circles, no input (benchmark, docs)
  int synthetic_zones = 6;                // with synthetic robots: zones in a grid
  double bench_seconds = 0;               // > 0: run this long, print the frame rate, exit
  bool Check(std::string* why) const;
};

// Exit status: 0, 2 on bad options/files or no display.
int RunViewer(const ViewerOptions& options);

}  // namespace birdseye::viewer
