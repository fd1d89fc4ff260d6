#include "viewer/draw.h"

#include <cfloat>
#include <cmath>
#include <cstdio>
#include <string>
#include <utility>

#include <Eigen/Eigenvalues>

#include "core/util/config_error.h"

namespace birdseye::viewer {

ImU32 RobotColor(size_t i) {
  static const ImU32 kPalette[] = {IM_COL32(255, 80, 40, 255),  IM_COL32(40, 170, 255, 255), IM_COL32(80, 220, 60, 255),
                                   IM_COL32(250, 200, 20, 255), IM_COL32(200, 80, 255, 255), IM_COL32(0, 220, 200, 255),
                                   IM_COL32(255, 120, 190, 255), IM_COL32(160, 120, 60, 255)};
  return kPalette[i % (sizeof(kPalette) / sizeof(kPalette[0]))];
}

ImU32 ZoneColor(bool stale) { return stale ? IM_COL32(220, 60, 60, 160) : IM_COL32(60, 200, 90, 110); }

namespace {
ImVec2 operator+(ImVec2 a, ImVec2 b) { return ImVec2(a.x + b.x, a.y + b.y); }
ImVec2 P(const MapView& v, double x, double y) {
  const Eigen::Vector2d s = v.ScreenFromPolygon(x, y);
  return ImVec2(static_cast<float>(s.x()), static_cast<float>(s.y()));
}
}  // namespace

bool DrawOptions::Check(std::string* why) const {
  for (const auto& [name, v] : {std::pair<const char*, double>{"label_scale", label_scale}, {"ellipse_sigma", ellipse_sigma},
                                {"background_aspect", background_aspect}}) {
    if (!(v > 0 && v < 1e6)) return util::Reject(why, std::string(name) + " must be within (0, 1e6), got " + util::FormatNumber(v));
  }
  return true;
}

void DrawMap(ImDrawList* dl, const Model& model, const MapView& view, const DrawOptions& o, ImVec2 min, ImVec2 max) {
  const auto& layout = model.layout();
  dl->PushClipRect(min, max, true);
  dl->AddRectFilled(min, max, IM_COL32(28, 30, 34, 255));
  const double w = layout.width > 0 ? layout.width : 5, l = layout.length > 0 ? layout.length : 5;
  dl->AddRectFilled(P(view, 0, l), P(view, w, 0), IM_COL32(48, 52, 58, 255));
  if (o.background) {
    const auto& b = layout.background;
    dl->AddImage(o.background, P(view, b.x, b.y + b.width * o.background_aspect), P(view, b.x + b.width, b.y));
  }
  // Metre grid with labels.
  for (int x = 0; x <= static_cast<int>(std::floor(w)); ++x) {
    dl->AddLine(P(view, x, 0), P(view, x, l), IM_COL32(80, 86, 96, 255));
    char t[16];
    std::snprintf(t, sizeof(t), "%d", x);
    dl->AddText(P(view, x, 0) + ImVec2(2, 2), IM_COL32(150, 150, 150, 255), t);
  }
  for (int y = 0; y <= static_cast<int>(std::floor(l)); ++y) {
    dl->AddLine(P(view, 0, y), P(view, w, y), IM_COL32(80, 86, 96, 255));
    char t[16];
    std::snprintf(t, sizeof(t), "%d", y);
    dl->AddText(P(view, 0, y) + ImVec2(-14, -14), IM_COL32(150, 150, 150, 255), t);
  }
  dl->AddRect(P(view, 0, l), P(view, w, 0), IM_COL32(170, 170, 170, 255), 0, 0, 2);
  // Zone footprints by health.
  std::map<std::string, const messages::ZoneHealth*> health;
  for (const auto& z : model.state().zones) health[z.node_id] = &z;
  for (const auto& [name, poly] : model.footprints()) {
    if (poly.size() < 3) continue;
    std::vector<ImVec2> pts;
    for (const auto& p : poly) pts.push_back(P(view, p.x(), p.y()));
    const auto it = health.find(name);
    const messages::ZoneHealth* h = it != health.end() ? it->second : nullptr;
    if (h && h->degraded) {
      // The camera moved: red, with the drift that a robot's position now carries.
      dl->AddConvexPolyFilled(pts.data(), static_cast<int>(pts.size()), IM_COL32(255, 40, 40, 45));
      dl->AddPolyline(pts.data(), static_cast<int>(pts.size()), kDegradedZoneColor, ImDrawFlags_Closed, 4);
      char text[96];
      std::snprintf(text, sizeof(text), "camera moved: floor %.1f mm, centre %.1f mm, %.1f px", h->drift_floor_mm, h->drift_mm,
                    h->drift_px);
      dl->AddText(pts[0] + ImVec2(4, 20), kDegradedZoneColor, text);
    } else {
      dl->AddPolyline(pts.data(), static_cast<int>(pts.size()), h ? ZoneColor(h->stale) : IM_COL32(120, 120, 120, 140),
                      ImDrawFlags_Closed, 2);
    }
    if (!o.dashboard) dl->AddText(pts[0] + ImVec2(4, 4), IM_COL32(180, 180, 180, 200), name.c_str());
  }
  // Regions, lanes and lines from the field file.
  for (const auto& r : layout.regions) {
    std::vector<ImVec2> pts;
    for (const auto& p : r.outline) pts.push_back(P(view, p.x(), p.y()));
    dl->AddPolyline(pts.data(), static_cast<int>(pts.size()), IM_COL32(230, 180, 60, 200), ImDrawFlags_Closed, 2);
    dl->AddText(pts[0] + ImVec2(4, -16), IM_COL32(230, 180, 60, 255), r.name.c_str());
  }
  for (const auto& lane : layout.lanes) {
    std::vector<ImVec2> pts;
    for (const auto& p : lane.centre) pts.push_back(P(view, p.x(), p.y()));
    dl->AddPolyline(pts.data(), static_cast<int>(pts.size()), IM_COL32(120, 160, 230, 60), 0,
                    std::max(1.0f, static_cast<float>(lane.width * view.px_per_m)));
    dl->AddPolyline(pts.data(), static_cast<int>(pts.size()), IM_COL32(170, 200, 255, 200), 0, 1);
    dl->AddText(pts[0] + ImVec2(4, 4), IM_COL32(170, 200, 255, 255), lane.name.c_str());
  }
  // Lines (finish lines, gates): crossing one is an event.
  for (const auto& line : layout.lines) {
    const ImVec2 a = P(view, line.a.x(), line.a.y()), b = P(view, line.b.x(), line.b.y());
    dl->AddLine(a, b, IM_COL32(240, 240, 240, 230), 3);
    dl->AddText(b + ImVec2(4, -16), IM_COL32(240, 240, 240, 255), line.name.c_str());
  }
  // Floor tags.
  for (const auto& t : layout.floor_tags) {
    const auto c = *layout.KnownTagCorners(t.id);
    ImVec2 q[4];
    for (int k = 0; k < 4; ++k) q[k] = P(view, c[k].x(), c[k].y());
    dl->AddQuadFilled(q[0], q[1], q[2], q[3], IM_COL32(230, 230, 230, 255));
    dl->AddQuad(q[0], q[1], q[2], q[3], IM_COL32(20, 20, 20, 255));
  }
  // Robots: trail, ellipse, body, heading, velocity, name.
  const float font = static_cast<float>(ImGui::GetFontSize() * o.label_scale * (o.dashboard ? 1.25 : 1.0));
  for (size_t i = 0; i < layout.robots.size(); ++i) {
    const auto& robot = layout.robots[i];
    const ImU32 color = RobotColor(i);
    const auto trail = model.trails().find(robot.name);
    if (trail != model.trails().end() && trail->second.size() > 1) {
      std::vector<ImVec2> pts;
      for (const auto& p : trail->second) pts.push_back(P(view, p.x, p.y));
      dl->AddPolyline(pts.data(), static_cast<int>(pts.size()), (color & 0x00ffffff) | 0x90000000, 0, 2);
    }
  }
  // Beliefs (under the robots' markers): each robot's own estimate as a ring in its colour with a heading tick, joined to
  // the truth by a thin line (the error a class sees), believed objects as small squares.
  for (const auto& b : model.CurrentBeliefs()) {
    size_t index = 0;
    for (size_t i = 0; i < layout.robots.size(); ++i) {
      if (layout.robots[i].name == b.robot) index = i;
    }
    const ImU32 color = RobotColor(index);
    if (b.has_pose) {
      const ImVec2 c = P(view, b.x, b.y);
      for (const auto& t : model.state().tracks) {
        if (t.robot == b.robot) dl->AddLine(P(view, t.x, t.y), c, IM_COL32(255, 255, 255, 200), 1);
      }
      dl->AddCircle(c, 9, color, 24, 2.5f);
      dl->AddLine(c, ImVec2(c.x + 14 * static_cast<float>(std::cos(b.yaw)), c.y - 14 * static_cast<float>(std::sin(b.yaw))), color, 2);
    }
    for (const auto& obj : b.objects) {
      const ImVec2 c = P(view, obj.x, obj.y);
      dl->AddRectFilled(ImVec2(c.x - 4, c.y - 4), ImVec2(c.x + 4, c.y + 4), kBeliefObjectColor);
      dl->AddRect(ImVec2(c.x - 4, c.y - 4), ImVec2(c.x + 4, c.y + 4), color, 0, 0, 1.5f);
    }
  }
  for (const auto& t : model.state().tracks) {
    size_t index = 0;
    const field::Robot* robot = nullptr;
    for (size_t i = 0; i < layout.robots.size(); ++i) {
      if (layout.robots[i].name == t.robot) {
        index = i;
        robot = &layout.robots[i];
      }
    }
    ImU32 color = RobotColor(index);
    if (t.state == messages::TrackState::kLost) color = IM_COL32(110, 110, 110, 255);
    const ImVec2 c = P(view, t.x, t.y);
    const float r = std::max(7.0f, static_cast<float>((robot && robot->radius > 0 ? robot->radius : 0.08) * view.px_per_m));
    // Uncertainty ellipse from the 2x2 covariance.
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(t.cov_xy);
    if (es.info() == Eigen::Success && es.eigenvalues().maxCoeff() > 0) {
      const double a = o.ellipse_sigma * std::sqrt(std::max(0.0, es.eigenvalues()[1])) * view.px_per_m;
      const double b = o.ellipse_sigma * std::sqrt(std::max(0.0, es.eigenvalues()[0])) * view.px_per_m;
      const Eigen::Vector2d axis = es.eigenvectors().col(1);
      const double phi = std::atan2(axis.y(), axis.x());
      ImVec2 pts[32];
      for (int k = 0; k < 32; ++k) {
        const double s = 2 * M_PI * k / 32, ex = a * std::cos(s), ey = b * std::sin(s);
        pts[k] = ImVec2(c.x + static_cast<float>(ex * std::cos(phi) - ey * std::sin(phi)),
                        c.y - static_cast<float>(ex * std::sin(phi) + ey * std::cos(phi)));
      }
      dl->AddPolyline(pts, 32, IM_COL32(255, 255, 255, 120), ImDrawFlags_Closed, 1);
    }
    const bool highlighted = o.highlight.count(t.robot) > 0;
    if (highlighted) dl->AddCircle(c, r + 6, IM_COL32(255, 255, 255, 255), 32, 3);
    dl->AddCircleFilled(c, r, color, 32);
    // Heading from the rim inwards is left clear: the centre pixel keeps the robot's colour.
    const double heading = t.yaw + (robot ? robot->yaw_offset : 0);
    const ImVec2 tip(c.x + static_cast<float>(1.6 * r * std::cos(heading)), c.y - static_cast<float>(1.6 * r * std::sin(heading)));
    const ImVec2 rim(c.x + static_cast<float>(0.5 * r * std::cos(heading)), c.y - static_cast<float>(0.5 * r * std::sin(heading)));
    dl->AddLine(rim, tip, IM_COL32(255, 255, 255, 255), 3);
    // Velocity arrow: 1 s ahead.
    if (std::hypot(t.vx, t.vy) > 0.02) dl->AddLine(c, P(view, t.x + t.vx, t.y + t.vy), (color & 0x00ffffff) | 0xc0000000, 2);
    char label[96];
    if (o.dashboard) {
      if (layout.lanes.empty()) {
        std::snprintf(label, sizeof(label), "%s\n%.2f m/s  %.1f m", t.robot.c_str(), model.average_speed(t.robot), model.distance_m(t.robot));
      } else {
        std::snprintf(label, sizeof(label), "%s\n%.2f m/s  %.1f m\nin lane %.0f%%", t.robot.c_str(), model.average_speed(t.robot),
                      model.distance_m(t.robot), 100 * model.time_in_lane(t.robot));
      }
    } else {
      std::snprintf(label, sizeof(label), "%s", t.robot.c_str());
    }
    // Beside the marker, flipped to its left when it would leave the map.
    const ImVec2 size = ImGui::GetFont()->CalcTextSizeA(font, FLT_MAX, 0, label);
    ImVec2 at(c.x + r + 4, c.y - r - font);
    if (at.x + size.x > max.x) at.x = c.x - r - 4 - size.x;
    if (at.y < min.y) at.y = c.y + r;
    dl->AddRectFilled(at, ImVec2(at.x + size.x, at.y + size.y), IM_COL32(0, 0, 0, o.dashboard ? 140 : 0));
    dl->AddText(ImGui::GetFont(), font, at, IM_COL32(255, 255, 255, 255), label);
  }
  dl->PopClipRect();
}

void DrawPanels(const Model& model, const DrawOptions& o, std::string* follow, bool recording, const std::string& source,
                float left, float width, float height) {
  const float h = (height - 20) / 3;
  const ImGuiWindowFlags flags = ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoResize | ImGuiWindowFlags_NoCollapse;
  ImGui::SetNextWindowPos(ImVec2(left, 5), ImGuiCond_Always);
  ImGui::SetNextWindowSize(ImVec2(width, h), ImGuiCond_Always);
  ImGui::Begin("Robots", nullptr, flags);
  if (ImGui::BeginTable("robots", 8, ImGuiTableFlags_Borders | ImGuiTableFlags_RowBg)) {
    for (const char* h : {"robot", "x m", "y m", "yaw deg", "speed m/s", "seen s ago", "zones", "state"}) ImGui::TableSetupColumn(h);
    ImGui::TableHeadersRow();
    for (const auto& t : model.state().tracks) {
      ImGui::TableNextRow();
      ImGui::TableNextColumn();
      if (ImGui::Selectable(t.robot.c_str(), follow && *follow == t.robot)) *follow = *follow == t.robot ? "" : t.robot;
      ImGui::TableNextColumn();
      ImGui::Text("%.3f", t.x);
      ImGui::TableNextColumn();
      ImGui::Text("%.3f", t.y);
      ImGui::TableNextColumn();
      ImGui::Text("%.1f", t.yaw * 180 / M_PI);
      ImGui::TableNextColumn();
      ImGui::Text("%.2f", std::hypot(t.vx, t.vy));
      ImGui::TableNextColumn();
      ImGui::Text("%.2f", std::max(0.0, (model.state().t_ns - t.last_seen_ns) * 1e-9));
      ImGui::TableNextColumn();
      std::string zones;
      for (const auto& z : t.zones) zones += (zones.empty() ? "" : ",") + z;
      ImGui::TextUnformatted(zones.c_str());
      ImGui::TableNextColumn();
      ImGui::TextUnformatted(messages::ToString(t.state).c_str());
    }
    ImGui::EndTable();
  }
  ImGui::TextDisabled("click a robot to follow it");
  ImGui::End();
  ImGui::SetNextWindowPos(ImVec2(left, 10 + h), ImGuiCond_Always);
  ImGui::SetNextWindowSize(ImVec2(width, h), ImGuiCond_Always);
  ImGui::Begin("Nodes", nullptr, flags);
  if (ImGui::BeginTable("nodes", 8, ImGuiTableFlags_Borders | ImGuiTableFlags_RowBg)) {
    for (const char* h : {"zone", "fps", "capture>result ms", ">aggregator ms", "drops", "clock ms", "calib px", "health"}) {
      ImGui::TableSetupColumn(h);
    }
    ImGui::TableHeadersRow();
    for (const auto& z : model.state().zones) {
      const auto st = model.statuses().find(z.node_id);
      const bool has = st != model.statuses().end();
      ImGui::TableNextRow();
      ImGui::TableNextColumn();
      ImGui::TextUnformatted(z.node_id.c_str());
      ImGui::TableNextColumn();
      ImGui::Text("%.1f", z.fps);
      ImGui::TableNextColumn();
      if (has) ImGui::Text("%.1f", st->second.capture_to_result_ms);
      ImGui::TableNextColumn();
      ImGui::Text("%.2f", z.transport_ms);
      ImGui::TableNextColumn();
      if (has) ImGui::Text("%llu/%llu", static_cast<unsigned long long>(st->second.dropped_frames),
                           static_cast<unsigned long long>(st->second.dropped_messages));
      ImGui::TableNextColumn();
      ImGui::Text("%.2f", z.clock_offset_ns * 1e-6);
      ImGui::TableNextColumn();
      if (has) ImGui::Text("%.3f", st->second.calibration_residual_px);
      ImGui::TableNextColumn();
      if (z.degraded && !z.stale) {
        ImGui::TextColored(ImVec4(1, 0.3f, 0.3f, 1), "moved %.1f mm", z.drift_floor_mm);
      } else {
        ImGui::TextColored(z.stale ? ImVec4(1, 0.3f, 0.3f, 1) : ImVec4(0.3f, 1, 0.4f, 1), z.stale ? "stale" : "ok");
      }
    }
    ImGui::EndTable();
  }
  ImGui::TextDisabled("drops: frames (latest-frame policy) / messages (aggregator absent)");
  ImGui::End();
  ImGui::SetNextWindowPos(ImVec2(left, 15 + 2 * h), ImGuiCond_Always);
  ImGui::SetNextWindowSize(ImVec2(width, h), ImGuiCond_Always);
  ImGui::Begin("Recording", nullptr, flags);
  ImGui::Text("source: %s", source.c_str());
  ImGui::Text("recording: %s", recording ? "on (aggregator)" : "replay / off");
  for (auto it = model.events().rbegin(); it != model.events().rend() && it - model.events().rbegin() < 8; ++it) {
    ImGui::Text("%s %s: %s", messages::KindName(*it).c_str(), it->subject.c_str(), it->detail.c_str());
  }
  ImGui::End();
  (void)o;
}

}  // namespace birdseye::viewer
