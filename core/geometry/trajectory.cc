#include "core/geometry/trajectory.h"

#include <algorithm>
#include <cmath>

#include "core/geometry/pose.h"
#include "core/util/config_error.h"
#include "core/util/delimited.h"

namespace birdseye::geometry {

namespace {

util::DelimitedOptions TrajectoryFormat() {
  util::DelimitedOptions options;
  options.header_column = 0;  // a first row whose t is not a number ("t,x,y,yaw") is a header
  return options;
}

std::vector<Pose2> FromRows(const util::DelimitedFile& file) {
  const std::string& path = file.path;
  std::vector<Pose2> out;
  for (const auto& row : file.rows) {
    Pose2 p;
    auto number = [&](size_t i, const char* column) { return util::NumberCell(file, row, i, column); };
    if (row.text.find(',') != std::string::npos) {
      if (row.cells.size() < 4) throw util::ConfigError(path, row.Where(), "expected t,x,y,yaw");
      p.t = number(0, "t");
      p.x = number(1, "x");
      p.y = number(2, "y");
      p.yaw = number(3, "yaw");
    } else {
      if (row.cells.size() < 8) throw util::ConfigError(path, row.Where(), "expected 8 TUM columns: t x y z qx qy qz qw");
      p.t = number(0, "t");
      p.x = number(1, "x");
      p.y = number(2, "y");
      util::CheckRange(number(3, "z"), util::Within(-kMaxTrajectoryCoordinate, kMaxTrajectoryCoordinate, "m"), path,
                       row.Where() + " column z");
      const double qx = number(4, "qx"), qy = number(5, "qy"), qz = number(6, "qz"), qw = number(7, "qw");
      const double norm = std::sqrt(qx * qx + qy * qy + qz * qz + qw * qw);
      if (!(norm > 0.5 && norm < 1.5)) {
        throw util::ConfigError(path, row.Where() + " columns qx qy qz qw",
                                "expected a unit quaternion (norm within 0.5..1.5), got norm " + util::FormatNumber(norm));
      }
      p.yaw = std::atan2(2 * (qw * qz + qx * qy), 1 - 2 * (qy * qy + qz * qz));
    }
    const std::string at = row.Where() + " column ";
    util::CheckRange(p.t, util::Within(-kMaxTrajectoryTime, kMaxTrajectoryTime, "s"), path, at + "t");
    util::CheckRange(p.x, util::Within(-kMaxTrajectoryCoordinate, kMaxTrajectoryCoordinate, "m"), path, at + "x");
    util::CheckRange(p.y, util::Within(-kMaxTrajectoryCoordinate, kMaxTrajectoryCoordinate, "m"), path, at + "y");
    util::CheckRange(p.yaw, util::Within(-kMaxTrajectoryYaw, kMaxTrajectoryYaw, "rad"), path, at + "yaw");
    if (out.size() >= kMaxTrajectoryPoses) {
      throw util::ConfigError(path, row.Where(), "more than " + std::to_string(kMaxTrajectoryPoses) + " poses");
    }
    out.push_back(p);
  }
  if (out.empty()) throw util::ConfigError(path, "", "no poses in the trajectory file");
  std::stable_sort(out.begin(), out.end(), [](const Pose2& a, const Pose2& b) { return a.t < b.t; });
  return out;
}

}  // namespace

std::vector<Pose2> LoadTrajectory(const std::string& path) {
  return FromRows(util::ReadDelimited(path, TrajectoryFormat(), "trajectory file"));
}

std::vector<Pose2> ParseTrajectory(const std::string& text, const std::string& source) {
  return FromRows(util::ParseDelimited(text, TrajectoryFormat(), source));
}

std::optional<Pose2> Interpolate(const std::vector<Pose2>& tr, double t, double max_gap_s) {
  if (tr.empty() || t < tr.front().t || t > tr.back().t) return std::nullopt;
  auto hi = std::lower_bound(tr.begin(), tr.end(), t, [](const Pose2& p, double v) { return p.t < v; });
  if (hi->t == t) return *hi;
  const auto lo = hi - 1;
  if (hi->t - lo->t > max_gap_s) return std::nullopt;
  const double dt = hi->t - lo->t, f = (t - lo->t) / dt;
  const double dyaw = geometry::WrapAngle(hi->yaw - lo->yaw);
  Pose2 p;
  p.t = t;
  if (lo->has_rates && hi->has_rates) {
    // Hermite basis on [0, 1]; rates scaled by the interval.
    const double f2 = f * f, f3 = f2 * f;
    const double h00 = 2 * f3 - 3 * f2 + 1, h10 = f3 - 2 * f2 + f, h01 = -2 * f3 + 3 * f2, h11 = f3 - f2;
    p.x = h00 * lo->x + h10 * dt * lo->vx + h01 * hi->x + h11 * dt * hi->vx;
    p.y = h00 * lo->y + h10 * dt * lo->vy + h01 * hi->y + h11 * dt * hi->vy;
    // Yaw stays linear: a tracker's yaw rate lags where a turn begins, and the linear form is
    // exact through steady turns anyway (measured: 0.68 deg heading RMSE against 0.76 cubic).
    p.yaw = geometry::WrapAngle(lo->yaw + f * dyaw);
    p.has_rates = true;
    p.vx = lo->vx + f * (hi->vx - lo->vx);
    p.vy = lo->vy + f * (hi->vy - lo->vy);
    p.yaw_rate = lo->yaw_rate + f * (hi->yaw_rate - lo->yaw_rate);
    return p;
  }
  p.x = lo->x + f * (hi->x - lo->x);
  p.y = lo->y + f * (hi->y - lo->y);
  p.yaw = geometry::WrapAngle(lo->yaw + f * dyaw);
  return p;
}

}  // namespace birdseye::geometry
