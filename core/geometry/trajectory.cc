#include "core/geometry/trajectory.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

#include "core/geometry/pose.h"
#include "core/util/error.h"

namespace birdseye::geometry {

std::vector<Pose2> LoadTrajectory(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw util::ConfigError(path, "", "trajectory file not found or unreadable");
  std::vector<Pose2> out;
  std::string line;
  int n = 0;
  while (std::getline(in, line)) {
    ++n;
    if (line.empty() || line[0] == '#') continue;
    const bool csv = line.find(',') != std::string::npos;
    std::string text = line;
    if (csv) std::replace(text.begin(), text.end(), ',', ' ');
    std::istringstream s(text);
    Pose2 p;
    if (csv) {
      if (!(s >> p.t >> p.x >> p.y >> p.yaw)) {
        if (out.empty() && n == 1) continue;  // a header row
        throw util::ConfigError(path, "line " + std::to_string(n), "expected t,x,y,yaw");
      }
    } else {
      double z, qx, qy, qz, qw;
      if (!(s >> p.t >> p.x >> p.y >> z >> qx >> qy >> qz >> qw)) {
        throw util::ConfigError(path, "line " + std::to_string(n), "expected 8 TUM columns: t x y z qx qy qz qw");
      }
      p.yaw = std::atan2(2 * (qw * qz + qx * qy), 1 - 2 * (qy * qy + qz * qz));
    }
    out.push_back(p);
  }
  std::stable_sort(out.begin(), out.end(), [](const Pose2& a, const Pose2& b) { return a.t < b.t; });
  return out;
}

std::optional<Pose2> Interpolate(const std::vector<Pose2>& tr, double t, double max_gap_s) {
  if (tr.empty() || t < tr.front().t || t > tr.back().t) return std::nullopt;
  auto hi = std::lower_bound(tr.begin(), tr.end(), t, [](const Pose2& p, double v) { return p.t < v; });
  if (hi->t == t) return *hi;
  const auto lo = hi - 1;
  if (hi->t - lo->t > max_gap_s) return std::nullopt;
  const double f = (t - lo->t) / (hi->t - lo->t);
  Pose2 p;
  p.t = t;
  p.x = lo->x + f * (hi->x - lo->x);
  p.y = lo->y + f * (hi->y - lo->y);
  p.yaw = geometry::WrapAngle(lo->yaw + f * geometry::WrapAngle(hi->yaw - lo->yaw));
  return p;
}

}  // namespace birdseye::geometry
