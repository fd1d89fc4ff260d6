#pragma once
// Planning a room: from its size, the camera height, the lens and resolution, the robots' tag
// and the camera price, the grid of zone cameras (nadir, spread evenly so that a tag anywhere in
// the room is wholly inside some camera's view and detected with at least min_probability, the
// neighbours' usable regions overlapping by at least `overlap`), the footprints' overlap, the pixels per tag edge at the worst point of the room,
// predicted detection probability and position error there (from a detection model measured by
// `birdseye-sim sweep`), and the cost per square metre. Footprints are taken at the robots' tag
// height, where the tags are.
#include <string>
#include <vector>

#include "core/geometry/camera_model.h"

namespace birdseye::plan {

// Detection probability and mean error by shortest tag edge in the image (px), as
// `birdseye-sim sweep --out DIR` writes DIR/detection_model.csv.
struct DetectionModel {
  struct Point {
    double edge_px, probability, mean_error_m;
  };
  std::vector<Point> points;  // sorted by edge_px
  std::string source;         // where it came from
  // Linear interpolation; clamped at the ends (0 below the first point when it is 0).
  double Probability(double edge_px) const;
  double MeanError(double edge_px) const;  // m; NaN where nothing was detected
};
// Throws util::ConfigError naming the file and line.
DetectionModel LoadDetectionModel(const std::string& path);
// Built in: `birdseye-sim sweep` with its defaults (pinhole 70 deg, 2.2 m, blur 0.8 px, noise 2,
// decimate 2), all 35 cells pooled, 2 px bins; regenerate with that command.
DetectionModel DefaultDetectionModel();

struct PlanInput {
  double room_width = 6, room_length = 4;  // m, along x and y
  double camera_height = 2.2;              // lens above the floor, m
  double tag_height = 0.1;                 // robots' tags above the floor, m
  double tag_size = 0.1;                   // black square, m
  double overlap = -1;                     // least overlap of neighbours' usable regions (where a whole tag is
                                           // seen), m (-1: half a tag diagonal)
  double camera_price = 60;                // per zone: camera + computer, any currency
  double min_probability = 0.95;           // a camera's usable region: tags detected at least this often
  geometry::CameraModel camera;            // the lens; MakeCamera builds an ideal one
  // False with *why naming birdseye-plan's option (--room, --camera-height, --tag, ...) and its range.
  bool Check(std::string* why) const;
};

// An ideal lens: principal point centred, no distortion beyond the model's own (equidistant
// fisheye or pinhole), fx = fy from the horizontal field of view.
geometry::CameraModel MakeCamera(geometry::LensModel model, int width, int height, double hfov_deg);

struct Camera {
  std::string name;     // zone1.., row by row from the lower left
  double x = 0, y = 0;  // above this floor point, m
};

struct Plan {
  PlanInput input;
  double footprint_width = 0, footprint_length = 0;  // at tag height, m
  double usable_width = 0, usable_length = 0;        // tag centres seen whole and detected often enough, m
  int nx = 0, ny = 0;
  double overlap_x = 0, overlap_y = 0;  // actual, m (0 when one column / row)
  std::vector<Camera> cameras;
  double worst_edge_px = 0;            // over the room, the best camera's shortest tag edge at the worst point
  double mean_edge_px = 0;             // averaged over the room
  double covered_fraction = 0;         // room points where some camera sees a whole tag
  double worst_probability = 0, mean_probability = 0;
  double worst_error_m = 0, mean_error_m = 0;
  double total_cost = 0, cost_per_m2 = 0;
};

// grid_step: spacing of the room points evaluated, m.
Plan MakePlan(const PlanInput& input, const DetectionModel& model, double grid_step = 0.05);

std::string PlanMarkdown(const Plan& p, const DetectionModel& model);
std::string CamerasCsv(const Plan& p);
// The coverage picture: room points coloured by the best camera's pixels per tag edge, camera
// footprints outlined, uncovered points red.
bool CoverageFigure(const Plan& p, const std::string& path, std::string* why);

}  // namespace birdseye::plan
