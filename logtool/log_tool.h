#pragma once
// birdseye-log: read the aggregator's MCAP recordings. A FILE argument may be one segment or a
// folder of segments (read in name order, which is time order).
//   info FILE                      segments, completeness, time span, messages per topic
//   replay FILE [--speed X]        republish world state, tracks and events on the aggregator's
//                                  PUB topics, paced by log time, so a viewer works unchanged
//   events FILE [--kind K] [--csv OUT]
//                                  the recorded events, one per line
//   export FILE --format tum|euroc|csv [--robot NAME] [--source world|track|belief] --out PATH
//                                  robot trajectories from the world states (TUM as evo reads it:
//                                  "t x y z qx qy qz qw", seconds; EuRoC: ns and w-first quaternion)
//   refuse FILE --field F --out NEW [fusion flags]
//                                  re-run fusion on the recorded zone frames (logtool/refuse.h)
#include <optional>
#include <string>
#include <vector>

#include "core/messages/messages.h"

namespace birdseye::logtool {

// Segment files of FILE (itself, or the .mcap files of a folder, sorted); empty when none.
std::vector<std::string> Segments(const std::string& path);

// One robot's pose at one world state.
struct PoseSample {
  int64_t t_ns;
  std::string robot;
  messages::Track track;
};

// Robot poses in time order from source "world" (confirmed and coasting tracks of every
// birdseye/world message), "track" (birdseye/track: fused at capture instants) or "belief"
// (robots' own estimates, birdseye/belief). *errors counts messages that did not decode.
enum class PoseSource { kWorld, kTrack, kBelief };
// "world", "track", "belief".
std::string ToString(PoseSource source);
// The source of a name as ToString gives it; nullopt for anything else.
std::optional<PoseSource> ParsePoseSource(const std::string& name);
std::vector<PoseSample> ReadPoses(const std::vector<std::string>& segments, uint64_t* errors,
                                  PoseSource source = PoseSource::kWorld);

// Options of `birdseye-log replay`.
struct ReplayOptions {
  double speed = 1.0;                     // playback speed factor (2: twice as fast as recorded)
  std::string endpoint = "tcp://*:5556";  // PUB endpoint to bind
  std::string secret_key;                 // --secret-key: serve CURVE like a keyed aggregator (its key: viewers keep their --aggregator-key); "": off
  std::string authorized;                 // --authorized: with --secret-key, admit only these keys (net/authorizer.h); "": any CURVE client
  // False with *why naming the option (--speed > 0, --publish not empty).
  bool Check(std::string* why) const;
};

// Options of `birdseye-log export`.
struct ExportOptions {
  std::string format;            // tum, euroc or csv
  std::string robot;             // one robot's trajectory (required for tum and euroc; empty: all, csv only)
  std::string source = "world";  // --source as typed: world, track or belief (ParsePoseSource)
  std::string out;               // output file
  // False with *why naming the option (--format, --source, --out) and what it accepts; whether
  // --robot names a robot of the log (and is given for tum and euroc) Export tells.
  bool Check(std::string* why) const;
};

// Writes samples of one robot (or all, for csv) in the format; false with *why on failure.
bool Export(const std::vector<PoseSample>& samples, const std::string& format, const std::string& robot,
            const std::string& out, std::string* why);

// birdseye-log's command line: validates each subcommand's options through its Check, logs
// them once at info (--log-level) and runs it. Returns 0, or 2 on bad options or input
// ("birdseye-log: error: WHY" on stderr).
int RunLogTool(int argc, char** argv);

}  // namespace birdseye::logtool
