#pragma once
// A made-up site for benchmarks and documentation: robots r1..rN driving circles over the field
// split into a grid of zones, one of them stale. No input; time is the sum of Advance's dt.
#include <vector>

#include "core/field/field_layout.h"
#include "core/messages/messages.h"
#include "core/vision/zone.h"
#include "viewer/feed.h"

namespace birdseye::viewer {

// The made-up site on `field`: its robots replaced by r1..r<robots> (tags 100.., 0.1 m tags,
// 0.08 m radius), its size 6 x 4 m when it has none, and a grid of ceil(zones / 2) x (1 or 2)
// nadir cameras 2 m up, each seeing its cell plus about 0.2 m around it.
void MakeSyntheticSite(int robots, int zones, field::FieldLayout* field, std::vector<vision::Zone>* cameras);

// The made-up world at t_s (s since the start), every robot of `field` confirmed: robot i on a
// circle of radius 0.2 + 0.03 * (13 i mod 10) m about (w (0.15 + 0.007 (37 i mod 100)),
// l (0.15 + 0.007 (61 i mod 100))) for a w x l field, at angle 0.5 t + i rad (counter-clockwise),
// heading along the circle; the health of zone1..zone<zones>, zone2 stale.
messages::WorldState SyntheticWorld(const field::FieldLayout& field, int zones, double t_s);

// Not thread-safe (see Feed).
class SyntheticFeed : public Feed {
 public:
  // zones: zone healths in each world state; fixed_step_s > 0: each Advance moves time on by
  // exactly this (s), whatever the wall time (reproducible screenshots); 0: by dt_s.
  explicit SyntheticFeed(int zones, double fixed_step_s = 0) : zones_(zones), fixed_step_s_(fixed_step_s) {}
  // Moves the made-up time on and feeds the model SyntheticWorld of its own layout.
  void Advance(double dt_s, Model* model) override;
  std::string Describe() const override;
  double time_s() const { return t_s_; }

 private:
  int zones_;
  double fixed_step_s_;
  int64_t steps_ = 0;
  double t_s_ = 0;
};

}  // namespace birdseye::viewer
