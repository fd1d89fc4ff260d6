#pragma once
// birdseye-viewer: a GLFW window with Dear ImGui drawing the map and panels, fed by one Feed
// (viewer/feed.h): live from the aggregator's PUB socket, from one node, from a recording
// (timeline, play/pause/speed/step) or a synthetic site. Headless use: --screenshot FILE after
// --frames N, under Xvfb with Mesa.
#include "viewer/options.h"

namespace birdseye::viewer {

// Checks the options (once), echoes them at info level, builds the model and the feed, and runs
// the window's loop until it is closed, the screenshot is written or the benchmark ends.
// Exit status: 0, 2 on bad options/files or no display. Logging must be initialised.
int RunViewer(const ViewerOptions& options);

}  // namespace birdseye::viewer
