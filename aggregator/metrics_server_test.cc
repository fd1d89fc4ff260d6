#include "aggregator/metrics_server.h"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <thread>

#include <gtest/gtest.h>

#include "aggregator/app.h"
#include "aggregator/metrics_testing.h"

namespace birdseye::aggregator {
namespace {

namespace fs = std::filesystem;

std::unique_ptr<MetricsServer> StartOrFail(MetricsServer::Render render, const std::string& listen = "tcp://127.0.0.1:0") {
  MetricsServerOptions o;
  o.listen = listen;
  std::string why;
  auto server = MetricsServer::Start(o, std::move(render), &why);
  EXPECT_TRUE(server) << why;
  return server;
}

HttpResponse GetOrFail(int port, const std::string& method, const std::string& path) {
  std::string why;
  const auto r = HttpRequest(port, method, path, &why);
  EXPECT_TRUE(r) << method << " " << path << ": " << why;
  return r.value_or(HttpResponse{});
}

TEST(MetricsEndpoint, TakesTheDocumentedFormsAndNamesTheFlagOtherwise) {
  std::string why;
  EXPECT_EQ(ParseMetricsEndpoint("tcp://*:9109", &why), (MetricsEndpoint{"", 9109})) << why;
  EXPECT_EQ(ParseMetricsEndpoint("tcp://127.0.0.1:9109", &why), (MetricsEndpoint{"127.0.0.1", 9109})) << why;
  EXPECT_EQ(ParseMetricsEndpoint(":9109", &why), (MetricsEndpoint{"", 9109})) << why;
  EXPECT_EQ(ParseMetricsEndpoint("9109", &why), (MetricsEndpoint{"", 9109})) << why;
  EXPECT_EQ(ParseMetricsEndpoint("tcp://127.0.0.1:0", &why), (MetricsEndpoint{"127.0.0.1", 0})) << why;
  for (const char* bad : {"", "tcp://*", "tcp://*:", "http://*:9109", "tcp://*:65536", "tcp://*:-1", "tcp://*:91x", "nine",
                          "tcp://[::1:9109", "tcp://a b:1"}) {
    why.clear();
    EXPECT_FALSE(ParseMetricsEndpoint(bad, &why)) << bad;
    EXPECT_NE(why.find("--metrics"), std::string::npos) << bad << ": " << why;
  }
}

TEST(MetricsEndpoint, TheAggregatorsOptionsCheckIt) {
  AppOptions o;
  o.field_path = "field.yaml";
  std::string why;
  EXPECT_TRUE(o.Check(&why)) << why << " (--metrics off by default)";
  o.metrics = "tcp://*:9109";
  EXPECT_TRUE(o.Check(&why)) << why;
  o.metrics = "tcp://*:http";
  EXPECT_FALSE(o.Check(&why));
  EXPECT_NE(why.find("--metrics"), std::string::npos) << why;
}

TEST(MetricsServer, GetMetricsAnswersTheRenderedTextWithThePrometheusContentType) {
  std::atomic<int> calls{0};
  auto server = StartOrFail([&calls] {
    ++calls;
    return "# HELP birdseye_x x.\n# TYPE birdseye_x gauge\nbirdseye_x " + std::to_string(calls.load()) + "\n";
  });
  ASSERT_TRUE(server);
  ASSERT_GT(server->port(), 0) << "port 0 picks a free port and reports it";
  for (int k = 1; k <= 3; ++k) {
    const HttpResponse r = GetOrFail(server->port(), "GET", "/metrics");
    EXPECT_EQ(r.status, 200);
    EXPECT_EQ(r.headers.at("content-type"), "text/plain; version=0.0.4; charset=utf-8");
    std::string why;
    const auto parsed = ParseExposition(r.body, &why);
    ASSERT_TRUE(parsed) << why << "\n" << r.body;
    EXPECT_EQ(parsed->Value("birdseye_x"), k) << "rendered afresh per scrape";
  }
}

TEST(MetricsServer, OtherPathsAre404OtherMethods405) {
  auto server = StartOrFail([] { return std::string("birdseye_x 1\n"); });
  ASSERT_TRUE(server);
  EXPECT_EQ(GetOrFail(server->port(), "GET", "/").status, 404);
  EXPECT_EQ(GetOrFail(server->port(), "GET", "/metricsx").status, 404);
  EXPECT_EQ(GetOrFail(server->port(), "GET", "/metrics/x").status, 404);
  EXPECT_EQ(GetOrFail(server->port(), "GET", "/index.html").status, 404);
  const HttpResponse post = GetOrFail(server->port(), "POST", "/metrics");
  EXPECT_EQ(post.status, 405);
  EXPECT_EQ(post.headers.at("allow"), "GET");
  EXPECT_EQ(GetOrFail(server->port(), "DELETE", "/metrics").status, 405);
  EXPECT_EQ(GetOrFail(server->port(), "GET", "/metrics").status, 200) << "still serving after the refusals";
}

TEST(MetricsServer, APortInUseFailsWithTheAddressNamed) {
  auto first = StartOrFail([] { return std::string(); });
  ASSERT_TRUE(first);
  MetricsServerOptions o;
  o.listen = "tcp://127.0.0.1:" + std::to_string(first->port());
  std::string why;
  EXPECT_FALSE(MetricsServer::Start(o, [] { return std::string(); }, &why));
  EXPECT_NE(why.find("--metrics tcp://127.0.0.1:" + std::to_string(first->port())), std::string::npos) << why;
  o.listen = "tcp://*:99999";
  EXPECT_FALSE(MetricsServer::Start(o, [] { return std::string(); }, &why));
  EXPECT_NE(why.find("--metrics"), std::string::npos) << why;
}

TEST(MetricsServer, ScrapesWhileTheLoopPublishesSeeWholeStates) {
  MetricsBoard board;
  auto server = StartOrFail([&board] { return RenderMetrics(board.Latest()); });
  ASSERT_TRUE(server);
  std::atomic<bool> done{false};
  std::thread loop([&] {
    for (int64_t i = 1; !done; ++i) {
      MetricsState s;
      s.start_ns = 0;
      s.now_ns = i * 1'000'000'000;
      s.ingest.frames = static_cast<uint64_t>(i);
      messages::ZoneHealth z;
      z.node_id = "zone1";
      z.frames = static_cast<uint64_t>(i);
      s.world.zones = {z};
      board.Publish(std::move(s));
    }
  });
  while (board.Latest().now_ns == 0) std::this_thread::yield();  // the loop's first state is out
  double last = 0;
  for (int k = 0; k < 20; ++k) {
    const HttpResponse r = GetOrFail(server->port(), "GET", "/metrics");
    std::string why;
    const auto p = ParseExposition(r.body, &why);
    ASSERT_TRUE(p) << why;
    const double frames = p->Value("birdseye_node_frames_received_total", {{"node", "zone1"}}).value_or(-1);
    EXPECT_EQ(p->Value("birdseye_uptime_seconds"), frames) << "one state per scrape, never torn";
    EXPECT_GE(frames, last);
    last = frames;
  }
  done = true;
  loop.join();
}

TEST(MetricsServer, StopsWithoutWaitingForCivetwebsListeningPoll) {
  // civetweb polls its listening socket for 2 s at a time; mg_stop alone took 1.7 s here.
  auto server = StartOrFail([] { return std::string("x 1\n"); });
  GetOrFail(server->port(), "GET", "/metrics");
  std::this_thread::sleep_for(std::chrono::milliseconds(300));  // the poll is under way
  const auto t0 = std::chrono::steady_clock::now();
  server.reset();
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 1.0);
}

TEST(MetricsServer, ServesOnIPv6Loopback) {
  std::string why;
  EXPECT_EQ(ParseMetricsEndpoint("tcp://[::]:9109", &why), (MetricsEndpoint{"::", 9109, true})) << why;
  EXPECT_EQ(ParseMetricsEndpoint("tcp://[::1]:0", &why), (MetricsEndpoint{"::1", 0, true})) << why;
  EXPECT_FALSE(ParseMetricsEndpoint("tcp://[nope]:9109", &why));
  EXPECT_NE(why.find("not an IPv6 address"), std::string::npos) << why;
  const int probe = ::socket(AF_INET6, SOCK_STREAM, 0);
  sockaddr_in6 loopback{};
  loopback.sin6_family = AF_INET6;
  loopback.sin6_addr = in6addr_loopback;
  const bool has_ipv6 = probe >= 0 && ::bind(probe, reinterpret_cast<const sockaddr*>(&loopback), sizeof loopback) == 0;
  if (probe >= 0) ::close(probe);
  if (!has_ipv6) GTEST_SKIP() << "no IPv6 loopback here";
  MetricsServerOptions o;
  o.listen = "tcp://[::1]:0";
  auto server = MetricsServer::Start(o, [] { return std::string("x 1\n"); }, &why);
  if (!server) {
    // Debian 12's civetweb is built without IPv6: a clear refusal, not civetweb's own words.
    EXPECT_NE(why.find("has no IPv6 support"), std::string::npos) << why;
    GTEST_SKIP() << why;
  }
  const int fd = ::socket(AF_INET6, SOCK_STREAM, 0);
  loopback.sin6_port = htons(static_cast<uint16_t>(server->port()));
  ASSERT_EQ(::connect(fd, reinterpret_cast<const sockaddr*>(&loopback), sizeof loopback), 0) << std::strerror(errno);
  const std::string request = "GET /metrics HTTP/1.1\r\nHost: [::1]\r\nConnection: close\r\n\r\n";
  ASSERT_EQ(::write(fd, request.data(), request.size()), static_cast<long>(request.size()));
  std::string reply;
  char buffer[4096];
  for (long n; (n = ::read(fd, buffer, sizeof buffer)) > 0;) reply.append(buffer, static_cast<size_t>(n));
  ::close(fd);
  EXPECT_EQ(reply.rfind("HTTP/1.1 200 OK", 0), 0u) << reply;
  EXPECT_NE(reply.find("\r\n\r\nx 1\n"), std::string::npos) << reply;
  const auto t0 = std::chrono::steady_clock::now();
  server.reset();
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 1.0);
}

TEST(RecordingTally, CountsEachSegmentOnceAtItsFinalSize) {
  const fs::path dir = fs::path(testing::TempDir()) / "birdseye_recording_tally";
  fs::remove_all(dir);
  fs::create_directories(dir);
  auto write = [](const fs::path& p, size_t bytes) { std::ofstream(p, std::ios::binary | std::ios::app) << std::string(bytes, 'x'); };
  RecordingTally tally;
  const std::string a = (dir / "a.mcap").string(), b = (dir / "b.mcap").string();
  write(a, 100);
  RecordingCounters c = tally.Update({a}, 7);
  EXPECT_TRUE(c.enabled);
  EXPECT_EQ(c.bytes, 100u);
  EXPECT_EQ(c.segments, 1u);
  EXPECT_EQ(c.messages, 7u);
  write(a, 50);
  EXPECT_EQ(tally.Update({a}, 8).bytes, 150u) << "the open segment grows";
  write(a, 25);  // written between the last look and the roll-over
  write(b, 10);
  c = tally.Update({a, b}, 9);
  EXPECT_EQ(c.bytes, 185u);
  EXPECT_EQ(c.segments, 2u);
  fs::remove(a);  // retention deletes the oldest segment
  c = tally.Update({b}, 9);
  EXPECT_EQ(c.bytes, 185u) << "bytes written stay counted";
  EXPECT_EQ(c.segments, 2u);
  EXPECT_EQ(tally.Update({}, 0).bytes, 185u);
}

}  // namespace
}  // namespace birdseye::aggregator
