#pragma once
// The published experiments of Tables II and III (../shared/docs/papers/001) in simulation:
// position error versus image resolution, and detection probability versus tag size x
// resolution, for one camera height and lens. Every cell renders its own scene (same mounting,
// same robots' paths, only the image size and the tag size change), runs the zone pipeline with
// the true calibration, and compares with the exact truth. Each robot pose in view is a trial;
// its tag's shortest projected edge (px) is kept, so the results also give detection
// probability and error as functions of pixels per tag edge, which birdseye-plan uses. Poses
// where another robot hides part of the tag are left out (counted as occluded).
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "core/geometry/camera_model.h"
#include "core/pipeline/zone_pipeline.h"
#include "sim/renderer.h"

namespace birdseye::sim {

struct SweepOptions {
  std::vector<std::pair<int, int>> resolutions = {{3840, 2160}, {3200, 1800}, {2560, 1440}, {1920, 1080},
                                                  {1366, 768},  {1280, 720},  {1024, 576}};
  std::vector<double> tag_sizes = {0.16, 0.13, 0.09, 0.065, 0.055};  // m (black square)
  double error_tag_size = 0.09;   // the tag whose errors make the error-vs-resolution table, m
  double camera_height = 2.2;     // m
  double hfov_deg = 70;           // horizontal field of view, degrees
  geometry::LensModel model = geometry::LensModel::kPinhole;
  double tilt_deg = 4;
  int robots = 6;                 // robots per frame
  int frames = 6;                 // frames per cell (robots at different places in each)
  double max_speed = 1.0;         // spreads the robots' places between frames, m/s
  RenderOptions render{2, 0.8, 2.0, 1, 25, 230};  // supersample 2, blur 0.8 px, noise 2 levels
  pipeline::ZonePipelineOptions pipeline;          // detector decimate 2 unless told
  uint32_t seed = 1;
  SweepOptions() { pipeline.detector.decimate = 2; }
  bool Check(std::string* why) const;
};

struct SweepTrial {
  int width = 0, height = 0;
  double tag_size = 0;
  double edge_px = 0;       // shortest projected edge of the tag, px
  bool detected = false;
  double error_x = 0, error_y = 0;  // detection - truth, m (when detected)
};

struct SweepCell {
  int width = 0, height = 0;
  double tag_size = 0;
  int trials = 0, detected = 0;
  int occluded = 0;  // poses in view but hidden by another robot (not trials)
  double mean_abs_x = 0, mean_abs_y = 0, mean_error = 0;  // over detections, m
  double min_edge_px = 0, mean_edge_px = 0;
  double Probability() const { return trials ? double(detected) / trials : 0; }
};

struct SweepResult {
  SweepOptions options;
  std::vector<SweepCell> cells;     // resolution-major, in the options' order
  std::vector<SweepTrial> trials;
  const SweepCell* Find(int width, int height, double tag) const;
};

// progress(done, total) after each cell.
SweepResult RunSweep(const SweepOptions& options, const std::function<void(int, int)>& progress = {});

// Detection probability and mean error by pixels per tag edge, from trials: bins of bin_px.
struct EdgeBin {
  double edge_px = 0;  // bin centre
  int trials = 0, detected = 0;
  double mean_error = 0;  // m
};
std::vector<EdgeBin> BinByEdge(const std::vector<SweepTrial>& trials, double bin_px);

// Tables II and III with the published figures beside ours (Markdown); CSV of cells and of the
// edge model.
std::string SweepMarkdown(const SweepResult& r);
std::string SweepCellsCsv(const SweepResult& r);
std::string EdgeModelCsv(const std::vector<EdgeBin>& bins);

// The published figures (Tables II and III of the 001 paper), nullopt-like -1 where the paper
// has no entry. The paper prints the largest resolution as "3480x2160"; we read it as 3840x2160.
double PublishedErrorX(int width, int height);
double PublishedErrorY(int width, int height);
double PublishedDetection(int width, int height, double tag_size);

}  // namespace birdseye::sim
