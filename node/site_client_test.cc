// The node's site client against a stand-in aggregator (a ROUTER socket the test answers from):
// the cache written atomically and used while the aggregator is down, a revision that does not
// load refused with the old configuration kept and the file and field named.
#include "node/site_client.h"

#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include <gtest/gtest.h>
#include <zmq.hpp>

#include "core/util/clock.h"
#include "core/util/config_error.h"
#include "core/wire/wire.h"

namespace birdseye::node {
namespace {

namespace fs = std::filesystem;

std::string Read(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

struct TempDir {
  TempDir() : path(fs::temp_directory_path() / ("site_client_test_" + std::to_string(::getpid()) + "_" + std::to_string(counter++))) {
    fs::remove_all(path);
  }
  ~TempDir() { fs::remove_all(path); }
  static inline int counter = 0;
  fs::path path;
};

// The example files as the aggregator serves them.
std::vector<messages::SiteFile> ExampleFiles() {
  return {{"field.yaml", Read("deploy/examples/field.yaml")}, {"zones/zone1.yaml", Read("deploy/examples/zone1.yaml")}};
}

// The example files with the zone's rotation broken.
std::vector<messages::SiteFile> BrokenFiles() {
  auto files = ExampleFiles();
  std::string& zone = files[1].content;
  const std::string key = "rotation: [0.99992007545626393";
  const auto at = zone.find(key);
  EXPECT_NE(at, std::string::npos);
  zone.replace(at, key.size(), "rotation: [3.5");
  return files;
}

// Plays the aggregator's site socket: answers each request with the reply `answer` makes.
class FakeSite {
 public:
  FakeSite() : socket_(context_, zmq::socket_type::router) {
    socket_.set(zmq::sockopt::linger, 0);
    socket_.bind("tcp://127.0.0.1:*");
    endpoint_ = socket_.get(zmq::sockopt::last_endpoint);
  }
  const std::string& endpoint() const { return endpoint_; }
  // Answers one waiting request, if any; the request's have_revision in *have.
  void Serve(const std::function<messages::SiteReply(const messages::SiteRequest&)>& answer) {
    zmq::message_t id, body;
    if (!socket_.recv(id, zmq::recv_flags::dontwait)) return;
    if (!socket_.recv(body, zmq::recv_flags::dontwait)) return;
    std::string why;
    const auto request = wire::DecodeSiteRequest(body.to_string(), &why);
    ASSERT_TRUE(request) << why;
    requests.push_back(*request);
    socket_.send(id, zmq::send_flags::sndmore);
    socket_.send(zmq::buffer(wire::Encode(answer(*request))), zmq::send_flags::none);
  }
  std::vector<messages::SiteRequest> requests;

 private:
  zmq::context_t context_;
  zmq::socket_t socket_;
  std::string endpoint_;
};

SiteClientOptions Options(const std::string& endpoint, const fs::path& cache) {
  SiteClientOptions o;
  o.endpoint = endpoint;
  o.node_id = "zone1";
  o.cache_dir = cache.string();
  o.poll_s = 0.05;
  o.reply_timeout_s = 0.5;
  return o;
}

// Polls client (and serves with site) until it returns a configuration or `requests` requests
// were answered, at most 5 s.
std::optional<SiteConfig> PollUntil(SiteClient* client, FakeSite* site, size_t requests,
                                    const std::function<messages::SiteReply(const messages::SiteRequest&)>& answer) {
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(5);
  while (std::chrono::steady_clock::now() < until) {
    if (auto c = client->Poll(util::WallNs())) return c;
    site->Serve(answer);
    if (site->requests.size() >= requests && client->stats().replies >= requests) return std::nullopt;
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  ADD_FAILURE() << "no configuration and fewer than " << requests << " answers within 5 s";
  return std::nullopt;
}

messages::SiteReply Serving(const std::vector<messages::SiteFile>& files, const std::string& revision,
                            const messages::SiteRequest& r) {
  messages::SiteReply reply;
  reply.revision = revision;
  if (r.have_revision == revision) reply.unchanged = true;
  else reply.files = files;
  return reply;
}

TEST(SiteClient, FetchesCachesAtomicallyAndStartsFromTheCacheWhenTheAggregatorIsDown) {
  TempDir cache;
  FakeSite site;
  const auto files = ExampleFiles();
  {
    SiteClient client(Options(site.endpoint(), cache.path));
    std::string why;
    EXPECT_FALSE(client.LoadCache(&why));
    EXPECT_NE(why.find(cache.path.string()), std::string::npos) << why;
    EXPECT_EQ(client.source(), "");
    const auto config = PollUntil(&client, &site, 100, [&](const auto& r) { return Serving(files, "r1", r); });
    ASSERT_TRUE(config);
    EXPECT_EQ(config->revision, "r1");
    EXPECT_EQ(config->zone.name, "zone1");
    EXPECT_EQ(config->zone.calibration_id, "dbdd84805d701144");
    EXPECT_FALSE(config->layout.floor_tags.empty());
    EXPECT_EQ(client.source(), "site");
    EXPECT_EQ(client.revision(), "r1");
    EXPECT_EQ(client.error(), "");
    // The cache: `current` links to the revision's folder, which holds the files as served, and
    // nothing temporary is left.
    EXPECT_EQ(fs::read_symlink(cache.path / "current"), fs::path("rev-r1"));
    EXPECT_EQ(Read(cache.path / "rev-r1/field.yaml"), files[0].content);
    EXPECT_EQ(Read(cache.path / "rev-r1/zones/zone1.yaml"), files[1].content);
    std::vector<std::string> entries;
    for (const auto& e : fs::directory_iterator(cache.path)) entries.push_back(e.path().filename().string());
    std::sort(entries.begin(), entries.end());
    EXPECT_EQ(entries, (std::vector<std::string>{"current", "rev-r1"}));
    // The next request says which revision it has, and the answer changes nothing.
    EXPECT_FALSE(PollUntil(&client, &site, site.requests.size() + 1, [&](const auto& r) { return Serving(files, "r1", r); }));
    EXPECT_EQ(site.requests.back().have_revision, "r1");
    EXPECT_EQ(site.requests.back().node_id, "zone1");
  }
  // The aggregator is down: a new client starts from the cache, which is "cache" until confirmed.
  SiteClient client(Options("tcp://127.0.0.1:1", cache.path));
  std::string why;
  const auto cached = client.LoadCache(&why);
  ASSERT_TRUE(cached) << why;
  EXPECT_EQ(cached->revision, "r1");
  EXPECT_EQ(cached->zone.calibration_id, "dbdd84805d701144");
  EXPECT_EQ(client.source(), "cache");
  const auto until = std::chrono::steady_clock::now() + std::chrono::milliseconds(300);
  while (std::chrono::steady_clock::now() < until) {
    EXPECT_FALSE(client.Poll(util::WallNs()));
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  EXPECT_FALSE(client.reachable());
  EXPECT_EQ(client.source(), "cache");
  EXPECT_EQ(client.revision(), "r1");
}

TEST(SiteCache, AFailedStoreLeavesTheCachedRevisionWhole) {
  TempDir cache;
  SiteCache store(cache.path.string(), "zone1");
  store.Store(ExampleFiles(), "r1");
  EXPECT_THROW(store.Store(BrokenFiles(), "r2"), util::ConfigError);
  EXPECT_THROW(store.Store({{"../escape.yaml", "x"}}, "r3"), util::ConfigError);
  EXPECT_FALSE(fs::exists(cache.path / "rev-r2"));
  EXPECT_FALSE(fs::exists(cache.path / ".incoming"));
  EXPECT_FALSE(fs::exists(cache.path.parent_path() / "escape.yaml"));
  std::string why;
  const auto loaded = store.Load(&why);
  ASSERT_TRUE(loaded) << why;
  EXPECT_EQ(loaded->revision, "r1");
  // A crash halfway through a store leaves a temporary folder behind: it is ignored, and the
  // next store replaces it.
  fs::create_directories(cache.path / ".incoming/zones");
  std::ofstream(cache.path / ".incoming/zones/zone1.yaml") << "half a file";
  EXPECT_EQ(store.Load(&why)->revision, "r1");
  store.Store(ExampleFiles(), "r4");
  EXPECT_EQ(store.Load(&why)->revision, "r4");
  EXPECT_FALSE(fs::exists(cache.path / "rev-r1"));
}

TEST(SiteClient, RefusesARevisionThatDoesNotLoadAndKeepsTheOldOne) {
  TempDir cache;
  FakeSite site;
  SiteClient client(Options(site.endpoint(), cache.path));
  ASSERT_TRUE(PollUntil(&client, &site, 100, [&](const auto& r) { return Serving(ExampleFiles(), "r1", r); }));
  const auto broken = BrokenFiles();
  const size_t asked = site.requests.size();
  EXPECT_FALSE(PollUntil(&client, &site, asked + 3, [&](const auto& r) { return Serving(broken, "r2", r); }));
  EXPECT_EQ(client.revision(), "r1");
  EXPECT_EQ(client.source(), "site");
  EXPECT_NE(client.error().find("site zones/zone1.yaml"), std::string::npos) << client.error();
  EXPECT_NE(client.error().find("polygon_from_camera.rotation"), std::string::npos) << client.error();
  EXPECT_EQ(client.stats().refused, 1u) << "the same refused revision is not loaded again";
  EXPECT_EQ(site.requests.back().have_revision, "r1");
  EXPECT_EQ(fs::read_symlink(cache.path / "current"), fs::path("rev-r1"));
  // Fixed on the aggregator: the new revision loads and the error clears.
  const auto fixed = PollUntil(&client, &site, site.requests.size() + 100, [&](const auto& r) { return Serving(ExampleFiles(), "r3", r); });
  ASSERT_TRUE(fixed);
  EXPECT_EQ(fixed->revision, "r3");
  EXPECT_EQ(client.error(), "");
}

TEST(SiteClient, ReportsTheAggregatorsErrorAndTheNodesOwnRefusal) {
  TempDir cache;
  FakeSite site;
  SiteClient client(Options(site.endpoint(), cache.path));
  messages::SiteReply missing;
  missing.error = "no zones/zone1.yaml in /srv/site";
  EXPECT_FALSE(PollUntil(&client, &site, 2, [&](const auto&) { return missing; }));
  EXPECT_EQ(client.error(), missing.error);
  EXPECT_EQ(client.revision(), "");
  EXPECT_EQ(client.source(), "");
  // The node's own check says no: not cached, not returned.
  client.SetAccept([](const SiteConfig&, std::string* why) {
    *why = "site zones/zone1.yaml: camera.image_width, camera.image_height: wrong size";
    return false;
  });
  EXPECT_FALSE(PollUntil(&client, &site, site.requests.size() + 2, [&](const auto& r) { return Serving(ExampleFiles(), "r1", r); }));
  EXPECT_NE(client.error().find("wrong size"), std::string::npos) << client.error();
  EXPECT_FALSE(fs::exists(cache.path / "current"));
}

TEST(SiteClient, OptionsNameTheFlagAndTheDefaultsFollowTheEnvironment) {
  SiteClientOptions o = Options("tcp://127.0.0.1:5558", "/tmp/x");
  std::string why;
  EXPECT_TRUE(o.Check(&why)) << why;
  o.poll_s = 0;
  EXPECT_FALSE(o.Check(&why));
  EXPECT_NE(why.find("--site-poll"), std::string::npos) << why;
  o = Options("tcp://127.0.0.1:5558", "/tmp/x");
  o.node_id = "../etc";
  EXPECT_FALSE(o.Check(&why));
  EXPECT_NE(why.find("--node-id"), std::string::npos) << why;
  EXPECT_EQ(DefaultSiteEndpoint("tcp://pi-agg:5555"), "tcp://pi-agg:5558");
  EXPECT_EQ(DefaultSiteEndpoint("tcp://pi-agg"), "");
  ::setenv("STATE_DIRECTORY", "/var/lib/birdseye:/var/lib/birdseye/recordings", 1);
  EXPECT_EQ(DefaultCacheDir("zone3"), "/var/lib/birdseye/site-zone3");
  ::unsetenv("STATE_DIRECTORY");
  ::setenv("HOME", "/home/pi", 1);
  EXPECT_EQ(DefaultCacheDir("zone3"), "/home/pi/.cache/birdseye/site-zone3");
}

}  // namespace
}  // namespace birdseye::node
