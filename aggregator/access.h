#pragma once
// Who may send what to the aggregator, when CURVE keys are on (docs/security.md). A sender's
// identity is its key file's place under --authorized (net/authorizer.h): "nodes/<node_id>",
// "robots/<robot>", "viewers/<name>"; "" means keys are off and everything is admitted.
//   zone frame, node status   only from nodes/<node_id> with that node_id   (else refused)
//   belief                    only from robots/<robot> with that robot
//   clock ping                only from nodes/<node_id> with that node_id
//   site request              only from nodes/<node_id> for that node's own zone
//   viewers                   nothing (they may only subscribe)
// Refusal reasons (IngestSummary::refused):
//   "role"               the identity's role may not send this kind of message
//   "identity_mismatch"  the right role, another name (node zone1 sending as zone2)
//   "revoked"            the key was removed from --authorized since the peer connected
// Pure functions, no state; thread-safe.
#include <optional>
#include <string>

#include "aggregator/ingest_router.h"
#include "aggregator/limits.h"  // Refusal

namespace birdseye::aggregator {

// The identity of a peer whose key was revoked after it connected: its messages are refused
// with "revoked" (the receive loop marks them, aggregator/app.cc).
Sender RevokedSender(const std::string& identity);

// The refusal, if any, of a message of kind ("frame", "status", "belief", "ping", "site")
// naming name (the node id, or the belief's robot) from sender. nullopt: admitted.
std::optional<Refusal> CheckAccess(const Sender& sender, const std::string& kind, const std::string& name);

}  // namespace birdseye::aggregator
