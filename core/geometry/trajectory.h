#pragma once
// Planar trajectories for evaluation: timestamped (x, y, yaw), read from TUM files (as
// `birdseye-log export --format tum` writes and evo reads: "t x y z qx qy qz qw", seconds) or
// CSV ("t,x,y,yaw" with an optional header), and interpolated in time.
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

// Reads a TUM or CSV trajectory (told apart by commas); throws util::ConfigError naming the file
// and line on malformed rows. Sorted by time.
std::vector<Pose2> LoadTrajectory(const std::string& path);

// As LoadTrajectory, from a file's text in memory; source names it in the errors.
std::vector<Pose2> ParseTrajectory(const std::string& text, const std::string& source);

// The pose at time t, interpolated linearly (yaw along the shorter arc), position by cubic
// Hermite when both neighbours have rates; nullopt outside the trajectory or across a gap longer than
// max_gap_s.
std::optional<Pose2> Interpolate(const std::vector<Pose2>& trajectory, double t, double max_gap_s);

}  // namespace birdseye::geometry
