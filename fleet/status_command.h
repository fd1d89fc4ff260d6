#pragma once
// `birdseye-fleet status`: listens to the aggregator's PUB socket (birdseye/status and
// birdseye/world), judges what it heard (fleet/fleet.h) and prints the table or JSON, once or
// again and again with --watch. main() parses flags into StatusOptions and calls RunStatus().
#include <string>

#include "fleet/fleet.h"
#include "net/security.h"

namespace birdseye::fleet {

struct StatusOptions {
  std::string aggregator = "tcp://127.0.0.1:5556";  // --aggregator: the aggregator's --publish endpoint (SUB, connected)
  double listen_s = 3.0;    // --listen: how long to listen before judging, s (node statuses come once a second)
  bool json = false;        // --json: one JSON object (fleet.h ToJson) instead of the table
  bool watch = false;       // --watch: redraw every --interval s until Ctrl-C; never exits 1
  double interval_s = 2.0;  // --interval: seconds between redraws with --watch
  VerdictOptions verdict;   // --stale-after, --moved-threshold
  net::ClientKeyFiles keys; // --secret-key (a viewer's key), --aggregator-key: CURVE to a keyed aggregator ("": off)
  // False with the first bad option (as typed) and its accepted range in *why.
  bool Check(std::string* why) const;
};

// Checks the options (exit 2, "birdseye-fleet: error: WHY"), connects, listens for --listen s
// and prints to stdout the table (ToText) or one JSON line (ToJson); with --watch again every
// --interval s (the terminal cleared first when stdout is one; with --json one line per redraw),
// judging everything heard since the start, so a node that stops goes stale. Exit status: the verdict (0 all well, 1 a node bad, 2 nothing heard: then also one
// "birdseye-fleet: error: ..." line on stderr naming the endpoint); with --watch 0 after Ctrl-C
// (SIGINT/SIGTERM), whatever the fleet's state. Throws std::runtime_error naming --aggregator
// when the endpoint cannot be connected to (RunTool turns it into exit 2).
int RunStatus(const StatusOptions& options);

}  // namespace birdseye::fleet
