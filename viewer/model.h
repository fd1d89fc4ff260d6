#pragma once
// What the viewer shows, free of any window: the field, zone footprints from their zone files,
// the latest world state, each robot's trail, recent events, and a replay timeline. Live and
// replay feed the same Feed(), so both draw through the same code.
#include <deque>
#include <map>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "core/field/field_layout.h"
#include "core/vision/zone.h"
#include "core/messages/messages.h"

namespace birdseye::viewer {

// Distance from a point to a polyline, m.
double DistanceToPolyline(const Eigen::Vector2d& p, const std::vector<Eigen::Vector2d>& line);

// The floor area a zone's camera sees: its image border cut with the floor plane, as a polygon
// (counter-clockwise seen from above), m. Empty when the camera does not see the floor.
std::vector<Eigen::Vector2d> ZoneFootprint(const vision::Zone& zone, int samples_per_edge = 16);

struct TrailPoint {
  int64_t t_ns;
  double x, y;
};

class Model {
 public:
  explicit Model(field::FieldLayout layout, double trail_seconds = 10);
  void AddZone(const vision::Zone& zone);
  // A new world state (live or replayed): replaces the current one, extends trails, and keeps
  // per-robot figures (distance driven, average speed).
  void Feed(const messages::WorldState& state);
  void AddEvent(const messages::Event& e);
  // A robot's own estimate (birdseye/belief): the newest per robot is kept; an older one is
  // ignored.
  void AddBelief(const messages::Belief& b);
  // Beliefs no older than max_age_s at the current state's time (shown beside the truth).
  std::vector<messages::Belief> CurrentBeliefs(double max_age_s = 0.5) const;
  void AddStatus(const messages::NodeStatus& s) { statuses_[s.node_id] = s; }
  const std::map<std::string, messages::NodeStatus>& statuses() const { return statuses_; }
  // Forgets state and trails (before replaying from another time).
  void Reset();

  const field::FieldLayout& layout() const { return layout_; }
  const messages::WorldState& state() const { return state_; }
  const std::map<std::string, std::deque<TrailPoint>>& trails() const { return trails_; }
  const std::map<std::string, std::vector<Eigen::Vector2d>>& footprints() const { return footprints_; }
  const std::deque<messages::Event>& events() const { return events_; }
  double distance_m(const std::string& robot) const;
  double average_speed(const std::string& robot) const;  // m/s over the time seen
  // Fraction of the time seen that the robot was inside some lane of the field (0..1).
  double time_in_lane(const std::string& robot) const;

 private:
  field::FieldLayout layout_;
  double trail_seconds_;
  messages::WorldState state_;
  std::map<std::string, std::deque<TrailPoint>> trails_;
  std::map<std::string, std::vector<Eigen::Vector2d>> footprints_;
  std::deque<messages::Event> events_;
  std::map<std::string, messages::NodeStatus> statuses_;
  std::map<std::string, messages::Belief> beliefs_;
  struct Figures {
    double distance = 0;
    int64_t first_ns = 0, last_ns = 0;
    bool has_last = false;
    double last_x = 0, last_y = 0;
    double in_lane_s = 0;
  };
  std::map<std::string, Figures> figures_;
};

}  // namespace birdseye::viewer
