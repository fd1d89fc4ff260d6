// The link on real ZeroMQ over loopback TCP: the test plays the aggregator with its own context.
#include "node/aggregator_link.h"

#include <atomic>
#include <chrono>
#include <cstdlib>
#include <thread>

#include <gtest/gtest.h>
#include <zmq.hpp>

#include "core/util/clock.h"
#include "core/wire/wire.h"

namespace birdseye::node {
namespace {

using Clock = std::chrono::steady_clock;

// A loopback endpoint with nothing listening on it (bound once by the system's choice, then
// closed).
std::string FreeEndpoint() {
  zmq::context_t context;
  zmq::socket_t s(context, zmq::socket_type::pull);
  s.set(zmq::sockopt::linger, 0);
  s.bind("tcp://127.0.0.1:*");
  return s.get(zmq::sockopt::last_endpoint);
}

// Polls the link until `sent` messages went out or 5 s passed.
bool PollUntilSent(AggregatorLink* link, uint64_t sent) {
  const auto until = Clock::now() + std::chrono::seconds(5);
  while (link->sent() < sent && Clock::now() < until) {
    link->Poll(util::WallNs());
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  return link->sent() >= sent;
}

// One two-part message (topic, payload) from a PULL socket; empty topic on timeout.
std::pair<std::string, std::string> Receive(zmq::socket_t* pull) {
  zmq::message_t topic, payload;
  if (!pull->recv(topic) || !topic.more() || !pull->recv(payload)) return {};
  return {topic.to_string(), payload.to_string()};
}

messages::ZoneFrame Frame(uint64_t seq) {
  messages::ZoneFrame f;
  f.node_id = "zone7";
  f.seq = seq;
  f.t_capture_ns = 1'000'000'000 + static_cast<int64_t>(seq) * 33'000'000;
  f.t_sent_ns = f.t_capture_ns + 4'000'000;
  f.image_width = 1280;
  f.image_height = 720;
  messages::Detection d;
  d.tag = 17;
  d.robot = "r2";
  d.corners_px = {Eigen::Vector2d(10.25, 20.5), Eigen::Vector2d(30, 20), Eigen::Vector2d(30, 40), Eigen::Vector2d(10, 40)};
  d.x = 1.5 + seq;
  d.y = -0.25;
  d.yaw = 0.75;
  d.cov_xy << 1e-6, 2e-7, 2e-7, 3e-6;
  f.detections = {d};
  f.known_tags = {1, 2, 17};
  return f;
}

LinkOptions Options(const std::string& endpoint) {
  LinkOptions o;
  o.endpoint = endpoint;
  o.node_id = "zone7";
  return o;
}

TEST(AggregatorLink, FramesAndStatusesArriveAtAPullSocketDecodedWhole) {
  zmq::context_t context;
  zmq::socket_t pull(context, zmq::socket_type::pull);
  pull.set(zmq::sockopt::linger, 0);
  pull.set(zmq::sockopt::rcvtimeo, 5000);
  pull.bind("tcp://127.0.0.1:*");
  AggregatorLink link(Options(pull.get(zmq::sockopt::last_endpoint)));
  for (uint64_t seq = 0; seq < 3; ++seq) link.SendFrame(Frame(seq));
  messages::NodeStatus status;
  status.node_id = "zone7";
  status.fps = 29.5;
  status.frames = 3;
  status.clock_offset_ns = -123456789;
  status.calibration_id = "cal-2026-12";
  link.SendStatus(status);
  ASSERT_TRUE(PollUntilSent(&link, 4)) << link.sent() << " sent";
  EXPECT_EQ(link.dropped(), 0u);
  EXPECT_EQ(link.queued(), 0u);
  std::string why;
  for (uint64_t seq = 0; seq < 3; ++seq) {
    const auto [topic, payload] = Receive(&pull);
    ASSERT_EQ(topic, wire::kTopicFrame);
    const auto f = wire::DecodeZoneFrame(payload, &why);
    ASSERT_TRUE(f) << why;
    const messages::ZoneFrame want = Frame(seq);
    EXPECT_EQ(f->node_id, "zone7");
    EXPECT_EQ(f->seq, seq);
    EXPECT_EQ(f->t_capture_ns, want.t_capture_ns);
    EXPECT_EQ(f->t_sent_ns, want.t_sent_ns);
    EXPECT_EQ(f->image_width, 1280u);
    EXPECT_EQ(f->known_tags, want.known_tags);
    ASSERT_EQ(f->detections.size(), 1u);
    const auto& d = f->detections[0];
    EXPECT_EQ(d.tag, 17);
    EXPECT_EQ(d.robot, "r2");
    EXPECT_DOUBLE_EQ(d.x, want.detections[0].x);
    EXPECT_DOUBLE_EQ(d.y, -0.25);
    EXPECT_DOUBLE_EQ(d.corners_px[0].x(), 10.25);
    EXPECT_DOUBLE_EQ(d.cov_xy(1, 1), 3e-6);
  }
  const auto [topic, payload] = Receive(&pull);
  ASSERT_EQ(topic, wire::kTopicStatus);
  const auto s = wire::DecodeNodeStatus(payload, &why);
  ASSERT_TRUE(s) << why;
  EXPECT_EQ(s->node_id, "zone7");
  EXPECT_DOUBLE_EQ(s->fps, 29.5);
  EXPECT_EQ(s->frames, 3u);
  EXPECT_EQ(s->clock_offset_ns, -123456789);
  EXPECT_EQ(s->calibration_id, "cal-2026-12");
}

TEST(AggregatorLink, WithNoAggregatorTheBoundedQueueDropsTheOldestWithoutBlocking) {
  const std::string endpoint = FreeEndpoint();
  LinkOptions o = Options(endpoint);
  o.queue_limit = 10;
  AggregatorLink link(o);
  Clock::duration slowest{};
  for (uint64_t seq = 0; seq < 100; ++seq) {
    link.SendFrame(Frame(seq));
    const auto t0 = Clock::now();
    link.Poll(util::WallNs());
    slowest = std::max(slowest, Clock::now() - t0);
  }
  EXPECT_LT(slowest, std::chrono::milliseconds(20)) << "Poll must never wait for a peer";
  EXPECT_EQ(link.sent(), 0u);
  EXPECT_EQ(link.dropped(), 90u);
  EXPECT_EQ(link.queued(), 10u);
  // An aggregator that comes up later gets the 10 newest, in order.
  zmq::context_t context;
  zmq::socket_t pull(context, zmq::socket_type::pull);
  pull.set(zmq::sockopt::linger, 0);
  pull.set(zmq::sockopt::rcvtimeo, 5000);
  pull.bind(endpoint);
  ASSERT_TRUE(PollUntilSent(&link, 10));
  std::string why;
  for (uint64_t seq = 90; seq < 100; ++seq) {
    const auto [topic, payload] = Receive(&pull);
    ASSERT_EQ(topic, wire::kTopicFrame);
    const auto f = wire::DecodeZoneFrame(payload, &why);
    ASSERT_TRUE(f) << why;
    EXPECT_EQ(f->seq, seq);
  }
  EXPECT_EQ(link.dropped(), 90u);
}

TEST(AggregatorLink, ClockOffsetFromARouterAnsweringWithAKnownOffset) {
  // The aggregator's clock runs 1234.5678901 s ahead of the node's.
  const int64_t offset_ns = 1'234'567'890'100;
  zmq::context_t context;
  zmq::socket_t router(context, zmq::socket_type::router);
  router.set(zmq::sockopt::linger, 0);
  router.set(zmq::sockopt::rcvtimeo, 20);
  router.bind("tcp://127.0.0.1:*");
  const std::string clock_endpoint = router.get(zmq::sockopt::last_endpoint);
  std::atomic<bool> stop{false};
  std::atomic<int> answered{0};
  std::string foreign_node;
  std::thread aggregator([&] {
    while (!stop) {
      zmq::message_t id, body;
      if (!router.recv(id) || !id.more() || !router.recv(body)) continue;
      std::string why;
      auto ping = wire::DecodePing(body.to_string(), &why);
      if (!ping) continue;
      if (ping->node_id != "zone7") foreign_node = ping->node_id;
      ping->t2_aggregator_ns = util::WallNs() + offset_ns;
      ping->t3_aggregator_ns = util::WallNs() + offset_ns;
      router.send(id, zmq::send_flags::sndmore);
      router.send(zmq::buffer(wire::Encode(*ping)), zmq::send_flags::none);
      ++answered;
    }
  });
  LinkOptions o = Options(FreeEndpoint());
  o.clock_endpoint = clock_endpoint;
  o.ping_period_s = 0.02;
  {
    AggregatorLink link(o);
    EXPECT_FALSE(link.clock_known());
    const auto until = Clock::now() + std::chrono::seconds(5);
    while ((answered < 10 || !link.clock_known()) && Clock::now() < until) {
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    stop = true;
    aggregator.join();
    // No reply after this: the figures hold still and belong to one exchange.
    std::this_thread::sleep_for(std::chrono::milliseconds(60));
    ASSERT_TRUE(link.clock_known());
    EXPECT_GE(answered.load(), 10);
    const double rtt_ns = link.clock_rtt_ms() * 1e6;
    // The true offset lies within half the delay of every exchange's; the estimate (the mean of
    // the least-delay quarter, clamped into those intervals' intersection) is within the least
    // delay of it (+2 ns of rounding).
    EXPECT_LE(std::abs(static_cast<double>(link.clock_offset_ns() - offset_ns)), rtt_ns + 2)
        << "rtt " << rtt_ns << " ns";
    EXPECT_LT(rtt_ns, 20e6) << "loopback";
    EXPECT_GE(link.clock_jitter_ms(), 0);
  }
  EXPECT_EQ(foreign_node, "");
}

TEST(AggregatorLink, ClosesPromptlyWithAClockEndpointAndNoPeer) {
  LinkOptions o = Options(FreeEndpoint());
  o.clock_endpoint = FreeEndpoint();
  o.ping_period_s = 5;
  const auto t0 = Clock::now();
  {
    AggregatorLink link(o);
    link.SendFrame(Frame(0));
    link.Poll(util::WallNs());
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    EXPECT_FALSE(link.clock_known());
  }
  EXPECT_LT(Clock::now() - t0, std::chrono::milliseconds(500));
}

TEST(LinkOptions, CheckNamesTheOptionAndItsRange) {
  auto why_of = [](const LinkOptions& o) {
    std::string why;
    EXPECT_FALSE(o.Check(&why));
    return why;
  };
  LinkOptions o = Options("tcp://127.0.0.1:5555");
  std::string why;
  EXPECT_TRUE(o.Check(&why)) << why;
  LinkOptions bad = o;
  bad.endpoint = "";
  EXPECT_NE(why_of(bad).find("--aggregator"), std::string::npos);
  bad = o;
  bad.node_id = "";
  EXPECT_NE(why_of(bad).find("--node-id"), std::string::npos);
  bad = o;
  bad.queue_limit = 0;
  EXPECT_NE(why_of(bad).find("--queue-limit: expected 1..100000"), std::string::npos);
  bad = o;
  bad.ping_period_s = 0;
  EXPECT_NE(why_of(bad).find("--ping-period: expected 0.01..60 s"), std::string::npos);
  bad = o;
  bad.clock.window = 0;
  EXPECT_NE(why_of(bad).find("--clock-window: expected 1..4096"), std::string::npos);
  EXPECT_THROW(AggregatorLink{bad}, std::invalid_argument);
}

TEST(AggregatorLink, AMalformedEndpointIsNamed) {
  try {
    AggregatorLink link(Options("tcp://no-port-here"));
    ADD_FAILURE() << "no error";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("tcp://no-port-here"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("--aggregator"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace birdseye::node
