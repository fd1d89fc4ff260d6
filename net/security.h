#pragma once
// How every birdseye socket is set up before it binds or connects: ZMQ_MAXMSGSIZE by what the
// socket carries (so a peer cannot make us allocate a 100 MB message), and CurveZMQ as server
// (own secret key; peers are checked by the ZAP handler, net/authorizer.h) or client (own
// secret key and the server's public key). Every program goes through Secure(); nothing else
// sets these options.
#include <cstdint>
#include <string>

namespace zmq {
class socket_t;
class message_t;
}
namespace CLI {
class App;
}

namespace birdseye::net {

// What a socket receives; the largest message it accepts (ZMQ_MAXMSGSIZE, an inbound limit:
// a larger message closes the connection) follows from it (MaxMessageBytes).
enum class SocketKind {
  kIngest,   // zone frames, node statuses, beliefs (the aggregator's PULL; a node's PUSH): 1 MiB
  kClock,    // clock pings (the aggregator's ROUTER, a node's DEALER): 64 KiB
  kRequest,  // small requests: subscriptions into a PUB or XPUB, requests to the node's --serve: 64 KiB
  kSite,     // site requests and replies, a zone file and field.yaml (ROUTER, DEALER): 8 MiB
  kWorld,    // world states, tracks, statuses, events, beliefs (a subscriber's SUB): 16 MiB, a
             // world state with hundreds of zones and tracks
  kCamera,   // replies and previews of the node's --serve (REQ, SUB): 64 MiB, a full-resolution
             // PNG of a 4056x3040 colour camera (37 MB uncompressed at worst) with room to spare
};

// The ZMQ_MAXMSGSIZE of kind, bytes.
int64_t MaxMessageBytes(SocketKind kind);

// A socket's CurveZMQ role and keys (Z85 text).
struct Curve {
  enum class Role { kOff, kServer, kClient };
  Role role = Role::kOff;
  std::string secret_z85;         // own secret key (server and client)
  std::string server_public_z85;  // the server's public key (client only)
  bool on() const { return role != Role::kOff; }
};

// Sets ZMQ_MAXMSGSIZE for kind and, unless curve is off, the CURVE options (a server also gets
// the ZAP domain "birdseye", so the handler sees every handshake). Call before bind/connect.
// Throws zmq::error_t when libzmq refuses an option; std::invalid_argument on a bad key.
void Secure(zmq::socket_t* socket, SocketKind kind, const Curve& curve = {});

// The ZAP User-Id of a received message ("nodes/zone3"; "" when the socket is not CURVE).
std::string UserIdOf(const zmq::message_t& message);
// The Z85 public key the sender's handshake was admitted with (the ZAP handler's "X-Key"
// property, net/authorizer.h); "" when the socket is not CURVE or no Authorizer admitted it.
std::string KeyOf(const zmq::message_t& message);

// A client's key files: --secret-key FILE and the server's public key (--aggregator-key FILE,
// or another flag such as --node-key), both or neither.
struct ClientKeyFiles {
  std::string secret_key;                  // --secret-key: own secret key file ("": keys off)
  std::string server_key;                  // the server's public key file ("": keys off)
  std::string server_flag = "--aggregator-key";  // how server_key is spelled on the command line
  bool enabled() const { return !secret_key.empty() || !server_key.empty(); }
  // True when neither or both are given and both load (net/keys.h's checks); otherwise false
  // with *why naming the flag ("--aggregator-key: given without --secret-key", or the flag and
  // the file's error).
  bool Check(std::string* why = nullptr) const;
  // The client role with both keys loaded (off when neither is given). Throws util::ConfigError
  // as Check says.
  Curve Load() const;
};

// Registers --secret-key and server_flag on app, writing into *files (which must outlive app).
// peer: what the server is, for the help text ("the aggregator").
void AddClientKeyFlags(CLI::App* app, ClientKeyFiles* files, const std::string& peer = "the aggregator");

// A server's role from its --secret-key file ("": off). Throws util::ConfigError naming the file.
Curve LoadServerKey(const std::string& secret_key_path);

}  // namespace birdseye::net
