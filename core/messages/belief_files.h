#pragma once
// A robot's belief given as files: its trajectory (TUM or CSV, core/geometry/trajectory.h) and
// the objects it believed it saw (CSV "t,label,x,y"), turned into Belief messages. Used by
// birdseye-belief to send them and by birdseye-eval to evaluate them.
#include <string>
#include <vector>

#include "core/geometry/trajectory.h"
#include "core/messages/messages.h"

namespace birdseye::messages {

// An object a robot believed it saw at time t (s), from a CSV file "t,label,x,y" (optional
// header; polygon frame, m).
struct TimedObservation {
  double t = 0;
  ObservedObject object;
};
// Throws util::ConfigError naming the file and line on a malformed row. Sorted by time.
std::vector<TimedObservation> LoadObservations(const std::string& path);

// Beliefs for one robot from a trajectory and (optionally) observations: one belief per pose,
// carrying the observations whose times are within half a frame of it; observations with no
// pose near them become object-only beliefs. Times in seconds become t_ns.
std::vector<Belief> BeliefsFromFiles(const std::string& robot, const std::vector<geometry::Pose2>& poses,
                                     const std::vector<TimedObservation>& observations);

}  // namespace birdseye::messages
