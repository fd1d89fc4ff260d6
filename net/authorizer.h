#pragma once
// The aggregator's ZAP handler (ZeroMQ's authentication protocol, RFC 27): a thread of its own on
// inproc://zeromq.zap.01 of the server's context that admits only CURVE keys found under the
// --authorized folder and names each admitted peer by the key file's place:
//   DIR/nodes/<node_id>.public    -> User-Id "nodes/<node_id>"
//   DIR/robots/<robot>.public     -> User-Id "robots/<robot>"
//   DIR/viewers/<name>.public     -> User-Id "viewers/<name>"
// Every message from that peer then carries the User-Id (zmq_msg_gets(msg, "User-Id")) and, as the
// ZAP metadata property "X-Key", the Z85 key it was admitted with (net::KeyOf).
// Unknown keys are denied at the handshake, counted and logged at a limited rate with the key
// (shortened Z85). The folder is rescanned when a file or folder in it changes (checked every
// rescan_period_s): new keys are admitted at the next handshake; a removed key is no longer
// Current(), so the messages of a peer still connected with it are refused by the caller.
#include <atomic>
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <set>
#include <string>
#include <thread>
#include <vector>

namespace zmq {
class context_t;
}

namespace birdseye::net {

struct AuthorizerOptions {
  std::string dir;               // --authorized: folder of nodes/, robots/, viewers/ *.public
  double rescan_period_s = 1.0;  // seconds between two checks of the folder for changes (0.05..60)
  // False with *why naming --authorized (missing, not a folder) or the period's range.
  bool Check(std::string* why = nullptr) const;
};

// The keys of an --authorized folder: public key (Z85) -> identity ("robots/r1"). Files that do
// not load, other names and other folders are skipped with a line in *problems (file and why);
// a key found twice keeps its first identity (sorted by path) and is a problem too.
std::map<std::string, std::string> ScanAuthorized(const std::string& dir, std::vector<std::string>* problems);

// Counters since start; read from any thread.
struct AuthorizerStats {
  uint64_t admitted = 0;  // handshakes admitted
  uint64_t denied = 0;    // handshakes denied (unknown key or not CURVE)
  uint64_t reloads = 0;   // rescans that changed the keys (the first load apart)
  size_t keys = 0;        // keys admitted now
};

class Authorizer {
 public:
  // Loads the folder and starts the handler on context (before any server socket of that context
  // binds). Throws std::invalid_argument naming --authorized when options fail Check or the ZAP
  // endpoint is taken; logs each problem of the first scan at warn.
  Authorizer(zmq::context_t* context, const AuthorizerOptions& options);
  ~Authorizer();
  Authorizer(const Authorizer&) = delete;
  Authorizer& operator=(const Authorizer&) = delete;

  // True when the folder as last scanned still names key (Z85, net::KeyOf of a message) identity
  // ("nodes/zone3"): a key removed, or replaced by a new key under the same name, is no longer
  // current, so a peer still connected with the old key is refused. With an empty key (a message
  // without the handler's X-Key property) only the identity is looked up. Thread-safe.
  bool Current(const std::string& identity, const std::string& key = "") const;
  AuthorizerStats stats() const;

 private:
  void Loop();
  // Rescans when the folder's tree changed since the last look; returns true when keys changed.
  bool Reload(bool force);

  AuthorizerOptions options_;
  zmq::context_t* context_;
  mutable std::mutex mutex_;
  std::map<std::string, std::string> identity_of_key_;  // under mutex_
  std::set<std::string> identities_;                    // under mutex_
  std::string tree_signature_;                          // handler thread (and constructor) only
  std::atomic<uint64_t> admitted_{0}, denied_{0}, reloads_{0};
  std::atomic<bool> stop_{false};
  struct Socket;
  std::unique_ptr<Socket> socket_;
  std::thread thread_;
};

}  // namespace birdseye::net
