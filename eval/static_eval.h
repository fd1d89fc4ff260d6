#pragma once
// The static accuracy protocol of the SSL LiDAR paper (../shared/docs/papers/002): a robot (tag)
// stands at surveyed positions; N samples per position give per-axis mean +- std against the
// known position; then mean error and mean std over all positions, over centralised and
// dispersed positions, and per zone (the paper's camera "quadrants").
//
// Positions file (CSV, optional header):
//   name,tag,x,y[,group[,t_from,t_to]]
// tag: the robot tag standing there; x, y: surveyed position, m; group: "central" or
// "dispersed" (empty: positions nearer the centroid of all positions than the median distance
// are central); t_from..t_to: the time window of its samples, s on the input's clock (empty:
// every sighting of that tag).
#include <string>
#include <vector>

#include "eval/inputs.h"

namespace birdseye::eval {

struct SurveyedPosition {
  std::string name;
  int tag = 0;
  double x = 0, y = 0;
  std::string group;  // central | dispersed
  double t_from = -1e300, t_to = 1e300;
};
// Reads a positions file (name,tag,x,y[,group[,t_from,t_to]], deploy/examples/positions.csv);
// throws util::ConfigError naming the file, line and column: a name empty or longer than
// field::kMaxNameLength, a tag outside tag36h11's 0..586 or not an integer, x or y not finite or
// beyond field::kMaxCoordinate m, t_to before t_from.
std::vector<SurveyedPosition> LoadPositions(const std::string& path);

struct AxisStats {
  double mean = 0, std = 0;  // of the samples, m
};
struct PositionResult {
  SurveyedPosition position;
  std::vector<std::string> zones;  // zones that delivered samples
  size_t samples = 0;
  AxisStats x, y;
  double error_x = 0, error_y = 0;  // |mean - surveyed| per axis, m
  double error = 0;                 // distance of the mean from the surveyed position, m
};
struct GroupSummary {
  std::string name;  // "all", "central", "dispersed", or a zone
  size_t positions = 0;
  double error_x = 0, error_y = 0, error = 0;  // mean over positions, m
  double std_x = 0, std_y = 0;                 // mean over positions, m
};
struct StaticResult {
  std::vector<PositionResult> positions;
  std::vector<GroupSummary> groups;  // all, central, dispersed
  std::vector<GroupSummary> zones;   // per zone, from that zone's own samples
  size_t missing = 0;                // positions without any sample
};

struct StaticOptions {
  int samples = 200;  // first N samples per position (0: all)
  // False with *why naming the option (--samples >= 0).
  bool Check(std::string* why) const;
};
StaticResult EvaluateStatic(const std::vector<SurveyedPosition>& positions, const FrameLog& frames, const StaticOptions& options);

std::string StaticMarkdown(const StaticResult& r);
std::string StaticCsv(const StaticResult& r);
// Error vectors on the map (scaled so the largest is visible), coloured by group.
bool StaticFigure(const StaticResult& r, const std::string& path, std::string* why);

}  // namespace birdseye::eval
