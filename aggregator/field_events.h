#pragma once
// Referee-style events from fused robot poses (AGILO paper §4, and a class's exercises):
// - region_enter / region_leave: a robot's position enters or leaves a region of the field
//   file; region_leave carries the time spent inside (value, s);
// - line_cross: the straight step between two consecutive poses of a robot crosses a line of the
//   field file; the event's time is interpolated along the step, detail says the direction
//   ("left to right" of the line's a -> b);
// - contact / contact_end: two robots' footprint circles (radius per robot in the field file)
//   touch / separate again (with a 5 mm hysteresis); value = centre distance, m.
// Robots without a radius take part in region and line events only. Pure: fed pose by pose.
#include <cstdint>
#include <map>
#include <set>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "core/field/field_layout.h"
#include "core/messages/messages.h"

namespace birdseye::aggregator {

struct FieldEventOptions {
  double contact_hysteresis_m = 0.005;  // separation beyond touching before contact_end, m
  double max_pose_age_s = 0.5;          // another robot's pose older than this is not used for contact, s
  double max_step_s = 1.0;              // a longer gap between poses is not a step (no line crossing), s
  // True when every field is in range; otherwise false with *why naming the option
  // (--contact-hysteresis, --max-pose-age, --max-step) and its accepted range.
  bool Check(std::string* why = nullptr) const;
};

// Value semantics: robots are held by index, never by pointer into the object itself, so a copy
// (or a moved-to object) is independent of its source. Not thread-safe.
class FieldEvents {
 public:
  FieldEvents(const field::FieldLayout& layout, const FieldEventOptions& options = {});
  // A robot's fused position at t_ns (aggregator clock); poses of one robot in time order
  // (older ones are ignored). Returns the events it causes.
  std::vector<messages::Event> Observe(const std::string& robot, int64_t t_ns, double x, double y);

  // Time robot has spent in region so far (closed visits plus an open one up to now_ns), s.
  double TimeInRegion(const std::string& robot, const std::string& region, int64_t now_ns) const;

 private:
  struct RobotState {
    std::string name;
    bool known = false;
    int64_t t_ns = 0;
    Eigen::Vector2d p = Eigen::Vector2d::Zero();
    double radius = 0;
    std::map<std::string, int64_t> inside_since = {};  // region -> entry time
    std::map<std::string, double> time_in = {};        // region -> closed visits, s
    std::set<std::string> touching = {};               // robots in contact with this one
    std::pair<int, int> cell{0, 0};               // where it sits in the contact grid
  };
  // Index of robot in robots_, added when new.
  size_t IndexOf(const std::string& robot);
  std::pair<int, int> CellOf(const Eigen::Vector2d& p) const;

  field::FieldLayout layout_;
  FieldEventOptions options_;
  std::vector<RobotState> robots_;       // layout robots first, then any other name observed
  std::map<std::string, size_t> index_;  // robot name -> index in robots_
  // Robots with a footprint by grid cell (edge: the largest contact distance), as indices into
  // robots_, so a pose is checked against its neighbours only.
  double cell_size_ = 1.0;
  std::map<std::pair<int, int>, std::vector<size_t>> grid_;
};

}  // namespace birdseye::aggregator
