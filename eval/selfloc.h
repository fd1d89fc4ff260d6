#pragma once
// Self-localisation evaluation: a robot's own pose estimate (belief) against birdseye's ground
// truth, time-aligned by interpolating the truth at each belief time. Figures as Table 2 of the
// AGILO paper (RMSE and standard deviation of position and heading) and as evo computes them:
// APE translation (no alignment) and RPE translation/rotation over consecutive belief poses
// (delta 1 frame), both in SE(2).
#include <string>
#include <vector>

#include "core/geometry/trajectory.h"
#include "core/util/statistics.h"

namespace birdseye::eval {

using geometry::Interpolate;
using geometry::LoadTrajectory;
using geometry::Pose2;

// Summary statistics of errors (n, mean, RMSE, population std, min, median, p95, max).
using Stats = util::Summary;

struct SelflocResult {
  std::string robot;
  size_t matched = 0;            // belief poses with truth at their time
  size_t unmatched = 0;          // belief poses outside the truth or across a gap
  Stats position_m;              // |p_belief - p_truth| (= evo APE translation, no alignment)
  Stats heading_deg;             // |wrap(yaw_belief - yaw_truth)|
  Stats rpe_trans_m, rpe_rot_deg;
  double bias_x_m = 0, bias_y_m = 0;  // mean belief - truth
  std::vector<double> position_errors_m;  // per matched pose, for histograms
};

struct SelflocOptions {
  double max_gap_s = 0.2;    // truth gaps longer than this are not interpolated across, s
  double time_offset_s = 0;  // added to belief times (a robot clock offset), s
  // False with *why naming the option (--max-gap > 0, --time-offset finite).
  bool Check(std::string* why) const;
};

SelflocResult EvaluateSelfloc(const std::string& robot, const std::vector<Pose2>& truth, const std::vector<Pose2>& belief,
                              const SelflocOptions& options);

// Markdown table and CSV of results, one row per robot.
std::string SelflocMarkdown(const std::vector<SelflocResult>& results);
std::string SelflocCsv(const std::vector<SelflocResult>& results);

}  // namespace birdseye::eval
