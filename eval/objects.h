#pragma once
// Hallucinations and oversights (AGILO paper §3.2): a believed object with no ground-truth object
// within a radius (default 0.3 m) is a hallucination; a ground-truth object with no believed
// object within the radius is an oversight. Ground-truth objects are the other tracked robots
// (anything carrying a tag is a robot of the field layout: a ball with a tag too), limited to a
// view radius around the observer when one is given. A robot that reports objects at all is
// taken to report everything it sees in every belief, so a belief without objects while others
// are near counts their oversights. A believed object labelled with the name of a robot that
// birdseye did not see at that instant is counted apart as unverifiable.
#include <map>
#include <string>
#include <vector>

#include "core/messages/messages.h"
#include "eval/selfloc.h"

namespace birdseye::eval {

struct ObjectBelief {
  double t = 0;  // s, same clock as the truth
  std::vector<messages::ObservedObject> objects;
};

struct ObjectOptions {
  double radius_m = 0.3;       // match radius, m
  double view_radius_m = 0;    // ground-truth objects farther than this from the observer are ignored (0: all), m
  double max_gap_s = 0.2;      // truth interpolation, as selfloc, s
  // False with *why naming the option (--radius > 0, --view-radius >= 0, --max-gap > 0).
  bool Check(std::string* why) const;
};

struct ObjectResult {
  std::string robot;
  size_t beliefs = 0;          // belief instants evaluated (truth available)
  size_t believed = 0;         // objects the robot reported
  size_t truth = 0;            // ground-truth objects it could have reported
  size_t matched = 0;
  size_t hallucinations = 0;   // believed, nothing true within the radius
  size_t oversights = 0;       // true, nothing believed within the radius
  size_t unverifiable = 0;     // believed objects naming a robot birdseye did not see then (not counted above)
  Stats match_error_m;         // distance of matched pairs
  double HallucinationRate() const { return believed ? double(hallucinations) / believed : 0; }
  double OversightRate() const { return truth ? double(oversights) / truth : 0; }
};

// truth: every robot's ground-truth trajectory by name (the observer's own included: it is
// skipped as an object and used for the view radius).
ObjectResult EvaluateObjects(const std::string& robot, const std::vector<ObjectBelief>& beliefs,
                             const std::map<std::string, std::vector<Pose2>>& truth, const ObjectOptions& options);

std::string ObjectsMarkdown(const std::vector<ObjectResult>& results, double radius_m);
std::string ObjectsCsv(const std::vector<ObjectResult>& results);

}  // namespace birdseye::eval
