#include "net/security.h"

#include <stdexcept>

#include <CLI/CLI.hpp>
#include <zmq.hpp>

#include "core/util/config_error.h"
#include "net/keys.h"

namespace birdseye::net {

int64_t MaxMessageBytes(SocketKind kind) {
  switch (kind) {
    case SocketKind::kIngest: return int64_t{1} << 20;
    case SocketKind::kClock: return int64_t{64} << 10;
    case SocketKind::kRequest: return int64_t{64} << 10;
    case SocketKind::kSite: return int64_t{8} << 20;
    case SocketKind::kWorld: return int64_t{16} << 20;
    case SocketKind::kCamera: return int64_t{64} << 20;
  }
  return int64_t{1} << 20;
}

void Secure(zmq::socket_t* socket, SocketKind kind, const Curve& curve) {
  socket->set(zmq::sockopt::maxmsgsize, MaxMessageBytes(kind));
  if (!curve.on()) return;
  if (!IsZ85Key(curve.secret_z85)) throw std::invalid_argument("CURVE: the secret key is not a 40-character Z85 key");
  if (curve.role == Curve::Role::kServer) {
    socket->set(zmq::sockopt::zap_domain, "birdseye");
    socket->set(zmq::sockopt::curve_server, 1);
    socket->set(zmq::sockopt::curve_secretkey, curve.secret_z85);
    return;
  }
  if (!IsZ85Key(curve.server_public_z85)) throw std::invalid_argument("CURVE: the server's public key is not a 40-character Z85 key");
  socket->set(zmq::sockopt::curve_serverkey, curve.server_public_z85);
  socket->set(zmq::sockopt::curve_publickey, PublicOfSecret(curve.secret_z85));
  socket->set(zmq::sockopt::curve_secretkey, curve.secret_z85);
}

std::string UserIdOf(const zmq::message_t& message) {
  // zmq_msg_gets takes a non-const message but does not change it.
  const char* user = zmq_msg_gets(const_cast<zmq::message_t&>(message).handle(), "User-Id");
  return user ? std::string(user) : std::string();
}

std::string KeyOf(const zmq::message_t& message) {
  const char* key = zmq_msg_gets(const_cast<zmq::message_t&>(message).handle(), "X-Key");
  return key ? std::string(key) : std::string();
}

bool ClientKeyFiles::Check(std::string* why) const {
  if (!enabled()) return true;
  if (secret_key.empty()) return util::Reject(why, server_flag + ": given without --secret-key (give both or neither)");
  if (server_key.empty()) return util::Reject(why, "--secret-key: given without " + server_flag + " (give both or neither)");
  try {
    (void)Load();
  } catch (const util::ConfigError& e) {
    const std::string flag = e.file() == secret_key ? "--secret-key" : server_flag;
    return util::Reject(why, flag + ": " + e.what());
  }
  return true;
}

Curve ClientKeyFiles::Load() const {
  Curve c;
  if (!enabled()) return c;
  c.role = Curve::Role::kClient;
  c.secret_z85 = LoadKeyFile(secret_key, true);
  c.server_public_z85 = LoadKeyFile(server_key, false);
  return c;
}

void AddClientKeyFlags(CLI::App* app, ClientKeyFiles* files, const std::string& peer) {
  app->add_option("--secret-key", files->secret_key, "own CURVE secret key file (mode 0600; with " + files->server_flag + ")");
  app->add_option(files->server_flag, files->server_key, "CURVE public key file of " + peer + " (with --secret-key)");
}

Curve LoadServerKey(const std::string& secret_key_path) {
  Curve c;
  if (secret_key_path.empty()) return c;
  c.role = Curve::Role::kServer;
  c.secret_z85 = LoadKeyFile(secret_key_path, true);
  return c;
}

}  // namespace birdseye::net
