#include "net/security.h"

#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <optional>
#include <thread>

#include <gtest/gtest.h>
#include <zmq.hpp>

#include "net/authorizer.h"
#include "net/keys.h"

namespace birdseye::net {
namespace {
namespace fs = std::filesystem;

// A keyed PULL server on a loopback port with its --authorized folder, and clients.
struct Server {
  explicit Server(const std::string& name) : dir(fs::temp_directory_path() / ("birdseye_security_test_" + name + "_" + std::to_string(::getpid()))) {
    fs::remove_all(dir);
    keys = WriteKeyPair((dir / "keys").string(), "aggregator");
    for (const char* role : {"nodes", "robots", "viewers"}) fs::create_directories(dir / "authorized" / role);
  }
  ~Server() {
    pull.reset();
    authorizer.reset();
    fs::remove_all(dir);
  }
  // Makes a client key; when role is given, authorizes it as role/name.
  KeyPair Client(const std::string& name, const std::string& role) {
    const KeyPair k = WriteKeyPair((dir / "keys").string(), name);
    if (!role.empty()) fs::copy_file(dir / "keys" / (name + ".public"), dir / "authorized" / role / (name + ".public"));
    return k;
  }
  void Start() {
    AuthorizerOptions ao;
    ao.dir = (dir / "authorized").string();
    ao.rescan_period_s = 0.05;
    authorizer = std::make_unique<Authorizer>(&context, ao);
    pull = std::make_unique<zmq::socket_t>(context, zmq::socket_type::pull);
    pull->set(zmq::sockopt::linger, 0);
    Secure(pull.get(), SocketKind::kIngest, Curve{Curve::Role::kServer, keys.secret_z85, ""});
    pull->bind("tcp://127.0.0.1:*");
    endpoint = pull->get(zmq::sockopt::last_endpoint);
  }
  // The User-Id of the first message within timeout, or nullopt when none arrives.
  std::optional<std::string> Receive(std::string* body = nullptr, int timeout_ms = 1500) {
    zmq::pollitem_t item{pull->handle(), 0, ZMQ_POLLIN, 0};
    zmq::poll(&item, 1, std::chrono::milliseconds(timeout_ms));
    zmq::message_t m;
    if (!(item.revents & ZMQ_POLLIN) || !pull->recv(m, zmq::recv_flags::dontwait)) return std::nullopt;
    if (body) *body = m.to_string();
    const char* user = zmq_msg_gets(m.handle(), "User-Id");
    return user ? std::string(user) : std::string("(none)");
  }
  fs::path dir;
  KeyPair keys;
  zmq::context_t context{1};
  std::unique_ptr<Authorizer> authorizer;
  std::unique_ptr<zmq::socket_t> pull;
  std::string endpoint;
};

// A PUSH client that sends one message with the given keys (curve off: a plain client).
struct Client {
  Client(const std::string& endpoint, const Curve& curve, SocketKind kind = SocketKind::kIngest) : push(context, zmq::socket_type::push) {
    push.set(zmq::sockopt::linger, 0);
    Secure(&push, kind, curve);
    push.connect(endpoint);
  }
  void Send(const std::string& body) { push.send(zmq::buffer(body), zmq::send_flags::dontwait); }
  zmq::context_t context{1};
  zmq::socket_t push;
};

Curve ClientOf(const KeyPair& own, const KeyPair& server) { return {Curve::Role::kClient, own.secret_z85, server.public_z85}; }

TEST(Authorizer, AdmitsOnlyKeysOfTheFolderAndNamesThem) {
  Server s("admit");
  const KeyPair node = s.Client("zone3", "nodes"), robot = s.Client("r1", "robots"), stranger = s.Client("stranger", "");
  s.Start();
  Client n(s.endpoint, ClientOf(node, s.keys)), r(s.endpoint, ClientOf(robot, s.keys));
  Client x(s.endpoint, ClientOf(stranger, s.keys)), plain(s.endpoint, Curve{});
  x.Send("stranger");
  plain.Send("plain");
  n.Send("node");
  std::string body;
  EXPECT_EQ(s.Receive(&body), "nodes/zone3");
  EXPECT_EQ(body, "node");
  r.Send("robot");
  EXPECT_EQ(s.Receive(&body), "robots/r1");
  EXPECT_EQ(body, "robot");
  EXPECT_EQ(s.Receive(&body, 300), std::nullopt) << "got " << body;
  EXPECT_TRUE(s.authorizer->Current("nodes/zone3"));
  EXPECT_FALSE(s.authorizer->Current("nodes/stranger"));
  const auto st = s.authorizer->stats();
  EXPECT_EQ(st.admitted, 2u);
  EXPECT_GE(st.denied, 1u) << "the stranger's handshake (the plain client fails before ZAP)";
  EXPECT_EQ(st.keys, 2u);
}

TEST(Authorizer, ReloadsWhenTheFolderChanges) {
  Server s("reload");
  const KeyPair late = s.Client("late", "");
  const KeyPair gone = s.Client("gone", "robots");
  s.Start();
  EXPECT_TRUE(s.authorizer->Current("robots/gone"));
  fs::remove(s.dir / "authorized" / "robots" / "gone.public");
  fs::copy_file(s.dir / "keys" / "late.public", s.dir / "authorized" / "robots" / "late.public");
  for (int i = 0; i < 100 && s.authorizer->Current("robots/gone"); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(20));
  EXPECT_FALSE(s.authorizer->Current("robots/gone"));
  EXPECT_TRUE(s.authorizer->Current("robots/late"));
  EXPECT_EQ(s.authorizer->stats().reloads, 1u);
  Client l(s.endpoint, ClientOf(late, s.keys)), g(s.endpoint, ClientOf(gone, s.keys));
  g.Send("gone");
  l.Send("late");
  EXPECT_EQ(s.Receive(), "robots/late");
  EXPECT_EQ(s.Receive(nullptr, 300), std::nullopt) << "the revoked key's new connection is denied";
}

TEST(Authorizer, AKeyReplacedUnderTheSameNameIsNoLongerCurrentForItsOpenConnection) {
  Server s("replaced");
  const KeyPair old_key = s.Client("zone1", "nodes");
  s.Start();
  Client old_client(s.endpoint, ClientOf(old_key, s.keys));
  // Each message's identity and the key it was admitted with, as the aggregator's loop reads them.
  auto receive = [&s](std::string* key) -> std::optional<std::string> {
    zmq::pollitem_t item{s.pull->handle(), 0, ZMQ_POLLIN, 0};
    zmq::poll(&item, 1, std::chrono::milliseconds(1500));
    zmq::message_t m;
    if (!(item.revents & ZMQ_POLLIN) || !s.pull->recv(m, zmq::recv_flags::dontwait)) return std::nullopt;
    *key = KeyOf(m);
    return UserIdOf(m);
  };
  std::string key;
  old_client.Send("before");
  ASSERT_EQ(receive(&key), "nodes/zone1");
  EXPECT_EQ(key, old_key.public_z85);
  EXPECT_TRUE(s.authorizer->Current("nodes/zone1", key));
  // The stolen key is replaced: a new pair under the same name.
  fs::remove(s.dir / "keys" / "zone1.public");
  fs::remove(s.dir / "keys" / "zone1.secret");
  const KeyPair new_key = WriteKeyPair((s.dir / "keys").string(), "zone1");
  fs::copy_file(s.dir / "keys" / "zone1.public", s.dir / "authorized" / "nodes" / "zone1.public", fs::copy_options::overwrite_existing);
  for (int i = 0; i < 100 && s.authorizer->Current("nodes/zone1", old_key.public_z85); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(20));
  old_client.Send("after");
  ASSERT_EQ(receive(&key), "nodes/zone1") << "the old connection stays open (its handshake is done)";
  EXPECT_EQ(key, old_key.public_z85);
  EXPECT_FALSE(s.authorizer->Current("nodes/zone1", key)) << "the replaced key must be refused";
  EXPECT_TRUE(s.authorizer->Current("nodes/zone1")) << "the name itself is still authorized";
  Client new_client(s.endpoint, ClientOf(new_key, s.keys));
  new_client.Send("new");
  ASSERT_EQ(receive(&key), "nodes/zone1");
  EXPECT_EQ(key, new_key.public_z85);
  EXPECT_TRUE(s.authorizer->Current("nodes/zone1", key));
}

TEST(Authorizer, SkipsFilesThatAreNotPublicKeys) {
  Server s("scan");
  s.Client("ok", "viewers");
  fs::copy_file(s.dir / "keys" / "ok.secret", s.dir / "authorized" / "viewers" / "ok.secret");
  std::ofstream(s.dir / "authorized" / "nodes" / "bad.public") << "nope\n";
  fs::create_directories(s.dir / "authorized" / "admins");
  std::vector<std::string> problems;
  const auto keys = ScanAuthorized((s.dir / "authorized").string(), &problems);
  ASSERT_EQ(keys.size(), 1u);
  EXPECT_EQ(keys.begin()->second, "viewers/ok");
  ASSERT_EQ(problems.size(), 3u);
  std::string all;
  for (const auto& p : problems) all += p + "\n";
  EXPECT_NE(all.find("admins: ignored"), std::string::npos) << all;
  EXPECT_NE(all.find("bad.public: expected one 40-character Z85"), std::string::npos) << all;
  EXPECT_NE(all.find("ok.secret: a SECRET key"), std::string::npos) << all;
}

TEST(Secure, MaxMessageSizeDropsLargerMessages) {
  zmq::context_t context(1);
  zmq::socket_t pull(context, zmq::socket_type::pull), push(context, zmq::socket_type::push);
  for (auto* s : {&pull, &push}) s->set(zmq::sockopt::linger, 0);
  Secure(&pull, SocketKind::kIngest);
  EXPECT_EQ(pull.get(zmq::sockopt::maxmsgsize), MaxMessageBytes(SocketKind::kIngest));
  pull.bind("tcp://127.0.0.1:*");
  push.connect(pull.get(zmq::sockopt::last_endpoint));
  push.send(zmq::buffer(std::string(MaxMessageBytes(SocketKind::kIngest) + 1, 'x')), zmq::send_flags::none);
  push.send(zmq::buffer(std::string("after")), zmq::send_flags::none);
  // The oversized message closes its connection; PUSH reconnects, so "after" may still arrive.
  std::vector<size_t> sizes;
  for (int i = 0; i < 5; ++i) {
    zmq::pollitem_t item{pull.handle(), 0, ZMQ_POLLIN, 0};
    zmq::poll(&item, 1, std::chrono::milliseconds(100));
    zmq::message_t m;
    while (pull.recv(m, zmq::recv_flags::dontwait)) sizes.push_back(m.size());
  }
  for (const size_t n : sizes) EXPECT_EQ(n, 5u) << "only \"after\" may arrive, never the oversized message";
  EXPECT_GE(MaxMessageBytes(SocketKind::kCamera), int64_t{4056} * 3040 * 3 + (1 << 20)) << "a full-resolution colour PNG fits";
}

TEST(ClientKeyFiles, CheckNamesTheFlag) {
  Server s("flags");
  ClientKeyFiles f;
  std::string why;
  EXPECT_TRUE(f.Check(&why));
  EXPECT_FALSE(f.Load().on());
  f.secret_key = (s.dir / "keys" / "aggregator.secret").string();
  EXPECT_FALSE(f.Check(&why));
  EXPECT_EQ(why, "--secret-key: given without --aggregator-key (give both or neither)");
  f.server_key = (s.dir / "keys" / "missing.public").string();
  EXPECT_FALSE(f.Check(&why));
  EXPECT_EQ(why.rfind("--aggregator-key: " + f.server_key + ": cannot read", 0), 0u) << why;
  f.server_key = (s.dir / "keys" / "aggregator.public").string();
  EXPECT_TRUE(f.Check(&why)) << why;
  EXPECT_EQ(f.Load().role, Curve::Role::kClient);
  f.secret_key.clear();
  f.server_flag = "--node-key";
  EXPECT_FALSE(f.Check(&why));
  EXPECT_EQ(why, "--node-key: given without --secret-key (give both or neither)");
}

}  // namespace
}  // namespace birdseye::net
