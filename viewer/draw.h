#pragma once
// Draws the model with Dear ImGui: the map (metre grid, zone footprints coloured by health,
// lines, floor tags, trails, robots with name, heading, velocity and uncertainty ellipse, robots'
// beliefs beside them) into a draw list, and the panels (robots, nodes, recording). One code path for live and replay.
#include <set>
#include <string>

#include <imgui.h>

#include "viewer/map_view.h"
#include "viewer/model.h"

namespace birdseye::viewer {

struct DrawOptions {
  bool dashboard = false;              // large labels, per-robot figures, no clutter
  std::set<std::string> highlight;     // robots drawn emphasised (dashboard)
  double label_scale = 1.0;            // text size factor
  double ellipse_sigma = 3.0;          // uncertainty ellipse at this many sigma (inflated to be seen)
  ImTextureID background = nullptr;    // the field's background image as a texture (nullptr: none)
  double background_aspect = 1.0;      // its height / width
  // False with *why when label_scale, ellipse_sigma or background_aspect is not a finite positive number.
  bool Check(std::string* why) const;
};

// The marker colour of robot i (also what tests look for at the robot's pixel).
ImU32 RobotColor(size_t index);
// The fill of an object a robot believes it sees (tests look for it at the object's pixel).
inline constexpr ImU32 kBeliefObjectColor = IM_COL32(255, 0, 255, 255);
// Zone footprint colours.
ImU32 ZoneColor(bool stale);
// A degraded zone's (camera_moved, ZoneHealth.degraded) outline; its footprint is also filled
// with a translucent red and labelled with its drift figures.
inline constexpr ImU32 kDegradedZoneColor = IM_COL32(255, 40, 40, 235);

// Draws the map inside [min, max] of the current window's draw list.
void DrawMap(ImDrawList* dl, const Model& model, const MapView& view, const DrawOptions& options, ImVec2 min, ImVec2 max);
// The robots, nodes and recording panels; `follow` names the robot to follow ("": none).
// The panels stack in a column at x = left, width px, from the top of the window.
void DrawPanels(const Model& model, const DrawOptions& options, std::string* follow, bool recording, const std::string& source,
                float left, float width, float height);

}  // namespace birdseye::viewer
