#pragma once
// What the evaluation tools read besides trajectory files:
// - a recording of the aggregator (one MCAP segment or a folder of them): ground truth from
//   "birdseye/track" (fused poses at capture instants; "birdseye/world" when a log has none),
//   robots' beliefs from "birdseye/belief", zone frames from "birdseye/frame";
// - the JSON lines a node writes (`birdseye-node --out FILE.jsonl`), one zone per file.
#include <map>
#include <string>
#include <vector>

#include "eval/objects.h"
#include "eval/selfloc.h"

namespace birdseye::eval {

struct Recording {
  std::map<std::string, std::vector<Pose2>> truth;           // by robot
  std::map<std::string, std::vector<Pose2>> belief;          // by robot, poses only
  std::map<std::string, std::vector<ObjectBelief>> objects;  // by robot, robots that report objects
  std::string truth_topic;                                   // where the truth came from
  size_t malformed = 0;                                      // messages that did not decode
  size_t incomplete_segments = 0;
};
// Throws util::ConfigError naming the path when it holds no segments or no ground truth.
Recording LoadRecording(const std::string& path);

// One robot-tag detection of one zone frame.
struct Sighting {
  double t = 0;         // capture time, s (node clock in JSON lines, aggregator clock in recordings)
  std::string zone;
  uint64_t seq = 0;
  int tag = 0;
  std::string robot;
  double x = 0, y = 0, yaw = 0;
};
struct FrameLog {
  std::map<std::string, std::vector<double>> frames;  // capture times of every frame, by zone
  std::vector<Sighting> sightings;                      // in input order
  size_t malformed = 0;
};
// Adds one input: an MCAP recording (file or folder), or "[ZONE=]FILE.jsonl" of a node (zone
// defaults to the file's stem). Throws util::ConfigError naming the file and line when it
// cannot be read.
void AddFrames(const std::string& input, FrameLog* log);

}  // namespace birdseye::eval
