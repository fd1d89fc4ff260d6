#pragma once
// birdseye-fleet status, the pure part: what was heard on the aggregator's PUB socket (every
// node's NodeStatus relayed on birdseye/status, the WorldState with its ZoneHealth and the
// aggregator's version on birdseye/world) turned into one line per node and a verdict for cron
// and monitoring. No sockets and no clock here: times are passed in (fleet/status_command.h
// listens and prints).
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "core/messages/messages.h"

namespace birdseye::fleet {

// What makes a node bad.
struct VerdictOptions {
  double stale_after_s = 3.0;       // --stale-after: a node whose last status is older is stale, s
  double moved_threshold_mm = 3.0;  // --moved-threshold: a floor drift past this is a moved camera, mm
  // False with the option as typed and its range in *why.
  bool Check(std::string* why) const;
};

// The exit status of `birdseye-fleet status`.
enum class Verdict {
  kOk = 0,           // every node heard, fresh, unmoved, on the aggregator's version, camera and config fine
  kBad = 1,          // at least one node is not (its line says why)
  kUnreachable = 2,  // nothing heard from the aggregator (or bad options)
};

// Everything heard so far, latest per node. Plain data; Feed() keeps the newest by receipt.
// Not thread-safe.
struct Heard {
  struct Status {
    messages::NodeStatus status;
    int64_t received_ns = 0;  // local clock at receipt, ns
  };
  std::map<std::string, Status> statuses;    // by node id
  std::optional<messages::WorldState> world;  // the latest world state
  int64_t world_received_ns = 0;              // local clock at its receipt, ns
  int64_t last_received_ns = 0;               // local clock at the latest message of either kind, ns
  uint64_t messages = 0;                      // well-formed messages heard
  uint64_t malformed = 0;                     // messages that did not decode or were refused (the listener counts them)

  // Keeps s as node s.node_id's latest status; false, keeping nothing, for a status without a
  // node id.
  bool Feed(const messages::NodeStatus& s, int64_t received_ns);
  // Keeps w as the latest world.
  void Feed(const messages::WorldState& w, int64_t received_ns);
};

// A version line "birdseye-node 0.1.0 (git 8242bbf)" taken apart.
struct Version {
  std::string program;  // "birdseye-node"
  std::string number;   // "0.1.0"
  std::string git;      // "8242bbf" (`git describe --always --dirty`); "" when built without git
};
// The parts of a util::VersionLine string; nullopt when it is not of that form ("" included).
std::optional<Version> ParseVersion(const std::string& line);
// "0.1.0 (git 8242bbf)", or "0.1.0" without git.
std::string ToString(const Version& v);
// Whether two builds are the same: equal version numbers and equal git ids (the program differs:
// a node and the aggregator built from one tree are the same build).
bool SameBuild(const Version& a, const Version& b);

// One node's line.
struct NodeLine {
  std::string node_id;
  std::optional<messages::NodeStatus> status;  // its latest status; nullopt: silent (known from ZoneHealth only)
  std::optional<messages::ZoneHealth> zone;     // the aggregator's view of it; nullopt when the world did not list it
  double last_seen_s = 0;     // since its latest status was heard (silent: since the aggregator's last frame from it), s; NaN never
  std::vector<std::string> problems;  // why it is bad, one reason each ("stale: no status for 4.2 s"); empty: OK
  bool ok() const { return problems.empty(); }
};

// The whole answer: what `status` prints and exits with.
struct FleetReport {
  std::string endpoint;            // the aggregator's PUB endpoint listened to
  bool heard = false;              // anything from it lately (within the stale time)
  double aggregator_last_seen_s = 0;  // since its latest message, s; NaN never
  std::string aggregator_version;  // from the latest world; "" when none heard
  uint64_t malformed = 0;          // messages heard that did not decode (Heard::malformed)
  std::vector<NodeLine> nodes;     // every node heard or listed by the aggregator, by node id
  Verdict verdict = Verdict::kUnreachable;
  std::string summary;             // one line: "2 nodes, all OK", "1 of 2 nodes bad: zone2", "nothing heard from ..."
};

// The table and verdict at now_ns (the clock of Heard's receipt times) for what was heard from
// endpoint. A node is bad when it is stale (no status for more than stale_after_s, never heard,
// or ZoneHealth.stale; "camera-only" instead when its fresh statuses carry no config and the
// aggregator never had a frame from it: a node set up before its zone exists), moved (ZoneHealth.degraded, or a measured drift_floor_mm past the
// threshold), on another build than the aggregator (or reports none), reports a config_error,
// or its camera is not ok. Unreachable when nothing was heard, or nothing within stale_after_s.
FleetReport Judge(const Heard& heard, int64_t now_ns, const std::string& endpoint, const VerdictOptions& options);

// The report for a terminal: a header line (the aggregator, its version, malformed messages when
// any), one aligned line per
// node whose last column is "ok" or its problems, and the summary line.
std::string ToText(const FleetReport& report);
// The report as one JSON object (no line breaks): {"aggregator": {"endpoint", "heard",
// "version", "last_seen_s", "malformed"}, "nodes": [{"node_id", "ok", "silent", "problems", "version",
// "uptime_s", "fps", "cpu_temperature_c", "clock_offset_ms", "clock_rtt_ms", "calibration_id",
// "drift" ({"floor_mm", "px", "mm", "tags"} or null when not measured), "config_source",
// "config_error", "site_revision", "camera_state", "last_seen_s", "stale", "degraded",
// "serve_endpoint", "reregistrations", "source_reopens", "bad_frames", "dropped_frames"}],
// "verdict": {"exit", "ok", "summary"}}; unknown numbers are null.
std::string ToJson(const FleetReport& report);

// "42s", "3m05s", "1h02m", "2d03h"; "-" for a negative or non-finite time.
std::string FormatUptime(double seconds);

}  // namespace birdseye::fleet
