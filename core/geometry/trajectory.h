#pragma once
// Planar trajectories for evaluation: timestamped (x, y, yaw), read from TUM files (as
// `birdseye-log export --format tum` writes and evo reads: "t x y z qx qy qz qw", seconds) or
// CSV ("t,x,y,yaw" with an optional header), and interpolated in time.
#include <cstddef>
#include <optional>
#include <string>
#include <vector>

namespace birdseye::geometry {

struct Pose2 {
  double t = 0;  // s
  double x = 0, y = 0, yaw = 0;
  // Rates at this pose when known (birdseye's fused tracks carry them): position interpolation
  // between two poses that both have them is cubic (Hermite), within a few um on steady turns
  // where the chord of a 10 Hz track sags by millimetres; yaw is always linear.
  bool has_rates = false;
  double vx = 0, vy = 0, yaw_rate = 0;  // m/s, m/s, rad/s
};

// The ranges LoadTrajectory accepts (every number must also be finite).
inline constexpr double kMaxTrajectoryTime = 1e10;       // |t|, s (Unix times are ~1.8e9)
inline constexpr double kMaxTrajectoryCoordinate = 1e4;  // |x|, |y|, |z|, m
inline constexpr double kMaxTrajectoryYaw = 1e4;         // |yaw| of CSV rows, rad (unwrapped yaw allowed)
inline constexpr size_t kMaxTrajectoryPoses = 10000000;  // rows of one file

// Reads a TUM or CSV trajectory (told apart by commas); throws util::ConfigError naming the file,
// the line and the column ("line 4 column x") on malformed rows and numbers out of the ranges
// above, and a TUM quaternion whose norm is not within 0.5..1.5. Sorted by time.
std::vector<Pose2> LoadTrajectory(const std::string& path);

// As LoadTrajectory, from a file's text in memory; source names it in the errors.
std::vector<Pose2> ParseTrajectory(const std::string& text, const std::string& source);

// The pose at time t, interpolated linearly (yaw along the shorter arc), position by cubic
// Hermite when both neighbours have rates; nullopt outside the trajectory or across a gap longer than
// max_gap_s.
std::optional<Pose2> Interpolate(const std::vector<Pose2>& trajectory, double t, double max_gap_s);

}  // namespace birdseye::geometry
