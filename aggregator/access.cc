#include "aggregator/access.h"

namespace birdseye::aggregator {

namespace {
constexpr const char* kRevoked = "revoked:";

// "nodes" for a frame, status, ping or site request; "robots" for a belief.
std::string RoleFor(const std::string& kind) { return kind == "belief" ? "robots" : "nodes"; }
}  // namespace

Sender RevokedSender(const std::string& identity) { return Sender{kRevoked + identity}; }

std::optional<Refusal> CheckAccess(const Sender& sender, const std::string& kind, const std::string& name) {
  const std::string& id = sender.identity;
  if (id.empty()) return std::nullopt;
  if (id.rfind(kRevoked, 0) == 0) return Refusal{"revoked", kind + " from a key no longer in --authorized"};
  const size_t slash = id.find('/');
  if (slash == std::string::npos) return Refusal{"role", "not an identity of --authorized: " + id.substr(0, 64)};
  const std::string role = id.substr(0, slash), own = id.substr(slash + 1);
  const std::string want = RoleFor(kind);
  if (role != want) return Refusal{"role", "a " + kind + " needs a key under " + want + "/, got " + id};
  if (own != name) return Refusal{"identity_mismatch", "a " + kind + " for '" + name.substr(0, 64) + "' from " + id};
  return std::nullopt;
}

}  // namespace birdseye::aggregator
