#include "viewer/synthetic_feed.h"

#include <algorithm>
#include <cmath>
#include <string>

#include <Eigen/Core>

namespace birdseye::viewer {

namespace {

// "r3", "zone2": appended rather than "r" + std::to_string(n), which GCC 12 warns about
// (-Wrestrict, a false positive).
std::string Numbered(const char* prefix, int n) {
  std::string s = prefix;
  s += std::to_string(n);
  return s;
}

}  // namespace

void MakeSyntheticSite(int robots, int zones, field::FieldLayout* f, std::vector<vision::Zone>* cameras) {
  f->robots.clear();
  for (int i = 0; i < robots; ++i) f->robots.push_back({Numbered("r", i + 1), 100 + i, 0.1, 0.1, 0, 0.08});
  if (f->width <= 0) f->width = 6;
  if (f->length <= 0) f->length = 4;
  cameras->clear();
  const int zx = std::max(1, (zones + 1) / 2), zy = zones > 1 ? 2 : 1;
  for (int j = 0; j < zy; ++j) {
    for (int i = 0; i < zx; ++i) {
      vision::Zone z;
      z.name = Numbered("zone", j * zx + i + 1);
      z.camera.width = 960;
      z.camera.height = 540;
      z.camera.fx = z.camera.fy = 960 * 2.0 / (f->width / zx + 0.4);
      z.camera.cx = 479.5;
      z.camera.cy = 269.5;
      Eigen::Matrix3d nadir;
      nadir << 1, 0, 0, 0, -1, 0, 0, 0, -1;
      z.polygon_from_camera.linear() = nadir;
      z.polygon_from_camera.translation() = Eigen::Vector3d((i + 0.5) * f->width / zx, (j + 0.5) * f->length / zy, 2.0);
      cameras->push_back(z);
    }
  }
}

messages::WorldState SyntheticWorld(const field::FieldLayout& layout, int zones, double t) {
  messages::WorldState w;
  w.t_ns = static_cast<int64_t>(t * 1e9);
  for (size_t k = 0; k < layout.robots.size(); ++k) {
    const int i = static_cast<int>(k);
    messages::Track tr;
    tr.robot = layout.robots[k].name;
    tr.tag = layout.robots[k].tag;
    const double cx = layout.width * (0.15 + 0.7 * ((i * 37) % 100) / 100.0), cy = layout.length * (0.15 + 0.7 * ((i * 61) % 100) / 100.0);
    const double r = 0.2 + 0.3 * ((i * 13) % 10) / 10.0, a0 = 0.5 * t + i;
    tr.x = cx + r * std::cos(a0);
    tr.y = cy + r * std::sin(a0);
    tr.yaw = a0 + M_PI / 2;
    tr.vx = -0.5 * r * std::sin(a0);
    tr.vy = 0.5 * r * std::cos(a0);
    tr.cov_xy = Eigen::Matrix2d::Identity() * 1e-6;
    tr.state = messages::TrackState::kConfirmed;
    w.tracks.push_back(tr);
  }
  for (int z = 0; z < zones; ++z) {
    messages::ZoneHealth& h = w.zones.emplace_back();
    h.node_id = Numbered("zone", z + 1);
    h.stale = z == 1;
    h.fps = 30;
    h.last_frame_ns = w.t_ns;
  }
  return w;
}

void SyntheticFeed::Advance(double dt_s, Model* model) {
  // Counted steps, not a running sum, so that frame n is at exactly n * fixed_step_s.
  t_s_ = fixed_step_s_ > 0 ? ++steps_ * fixed_step_s_ : t_s_ + dt_s;
  model->Feed(SyntheticWorld(model->layout(), zones_, t_s_));
}

std::string SyntheticFeed::Describe() const {
  return "synthetic: robots on circles, " + std::to_string(zones_) + " zones";
}

}  // namespace birdseye::viewer
