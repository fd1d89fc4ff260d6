#pragma once
// Marker detection robustness, Table 1 of the AGILO paper (../shared/docs/papers/000):
// - static: markers lying still; rate = frames of a zone showing the marker / frames of that
//   zone, for the zone that sees it most (the one it lies in);
// - removed: markers taken away; rate = frames falsely showing it / frames, for the zone with
//   the most false detections (0 % unless falsely detected);
// - dynamic: a robot driving; per zone, a visit runs from a detection to the next detection
//   less than visit_gap_s later; rate = frames with the marker / frames within visits, over all
//   zones. (Frames at the very edges of a visit where the marker was missed are not counted.)
#include <string>
#include <vector>

#include "eval/inputs.h"

namespace birdseye::eval {

enum class Experiment { kStatic, kRemoved, kDynamic };
std::string ToString(Experiment e);

struct MarkerRate {
  int tag = 0;
  size_t frames = 0;    // frames considered
  size_t detected = 0;  // of them, frames showing the marker
  std::string zone;     // the zone the rate comes from ("" for dynamic: all)
  double Rate() const { return frames ? double(detected) / frames : 0; }
};
struct ExperimentResult {
  Experiment experiment;
  size_t frames = 0;  // frames in the input, all zones
  std::vector<MarkerRate> markers;
  double MeanRate() const;
};

struct RobustnessOptions {
  double visit_gap_s = 1.0;  // dynamic: a longer gap ends a visit, s
  // False with *why naming the option (--visit-gap > 0).
  bool Check(std::string* why) const;
};
ExperimentResult EvaluateRobustness(Experiment experiment, const std::vector<int>& tags, const FrameLog& frames,
                                    const RobustnessOptions& options);

std::string RobustnessMarkdown(const std::vector<ExperimentResult>& results);
std::string RobustnessCsv(const std::vector<ExperimentResult>& results);
bool RobustnessFigure(const std::vector<ExperimentResult>& results, const std::string& path, std::string* why);

}  // namespace birdseye::eval
