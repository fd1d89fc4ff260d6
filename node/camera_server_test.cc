// The camera service on loopback: the server of node/camera_server.h against the client of
// remote/camera_client.h (and raw sockets for what a client never sends).
#include "node/camera_server.h"

#include <atomic>
#include <chrono>
#include <random>
#include <thread>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <zmq.hpp>

#include "core/util/clock.h"
#include "core/util/config_error.h"
#include "core/wire/wire.h"
#include "remote/camera_client.h"

namespace birdseye::node {
namespace {

using std::chrono::milliseconds;

// The frame of sequence number seq: seeded noise, so a test can rebuild it bit for bit.
cv::Mat NoiseFrame(uint64_t seq, int width = 320, int height = 240) {
  cv::Mat m(height, width, CV_8UC1);
  cv::RNG rng(seq * 7919 + 1);
  rng.fill(m, cv::RNG::UNIFORM, 0, 256);
  return m;
}

// A server on a free pair of loopback ports (a seeded scan, so parallel tests rarely collide).
std::unique_ptr<CameraServer> StartOnFreePort(CameraServerOptions o) {
  static std::mt19937 rng(std::random_device{}());
  for (int attempt = 0; attempt < 50; ++attempt) {
    const int port = 20000 + 2 * static_cast<int>(rng() % 10000);
    o.endpoint = "tcp://127.0.0.1:" + std::to_string(port);
    try {
      return std::make_unique<CameraServer>(o);
    } catch (const util::ConfigError&) {
    }
  }
  ADD_FAILURE() << "no free port pair";
  return nullptr;
}

CameraServerOptions Options() {
  CameraServerOptions o;
  o.node_id = "zone7";
  return o;
}

// Offers frames seq = first, first + 1, ... every period on a thread of its own, as the node
// loop would, until destroyed. The result (optional) goes with every frame.
class Offerer {
 public:
  Offerer(CameraServer* server, uint64_t first, milliseconds period, const pipeline::ZoneFrameResult* result = nullptr,
          int width = 320, int height = 240)
      : thread_([=, this] {
          for (uint64_t seq = first; !stop_; ++seq) {
            pipeline::Frame f;
            f.gray = NoiseFrame(seq, width, height);
            f.seq = seq;
            f.t_capture_ns = static_cast<int64_t>(seq) * 1000;
            server->Offer(f, result);
            offered_ = seq;
            std::this_thread::sleep_for(period);
          }
        }) {}
  ~Offerer() {
    stop_ = true;
    thread_.join();
  }
  uint64_t offered() const { return offered_; }

 private:
  std::atomic<bool> stop_{false};
  std::atomic<uint64_t> offered_{0};
  std::thread thread_;
};

double SecondsSince(int64_t t0_ns) { return (util::MonotonicNs() - t0_ns) * 1e-9; }

TEST(CameraServerOptions, EachBadOptionIsNamedWithItsRange) {
  std::string why;
  CameraServerOptions o = Options();
  o.endpoint = "tcp://*:5560";
  EXPECT_TRUE(o.Check(&why)) << why;
  o.endpoint = "tcp://*:65535";
  EXPECT_FALSE(o.Check(&why));
  EXPECT_NE(why.find("--serve"), std::string::npos) << why;
  o.endpoint = "ipc:///tmp/x";
  EXPECT_FALSE(o.Check(&why));
  EXPECT_NE(why.find("'ipc:///tmp/x'"), std::string::npos) << why;
  o = Options();
  o.preview_fps = 3;
  EXPECT_FALSE(o.Check(&why));
  EXPECT_NE(why.find("--preview-fps"), std::string::npos) << why;
  EXPECT_NE(why.find("(0, 2]"), std::string::npos) << why;
  o.preview_fps = 0;
  EXPECT_FALSE(o.Check(&why));
  o = Options();
  o.preview_width = 8;
  EXPECT_FALSE(o.Check(&why));
  EXPECT_NE(why.find("--preview-width: expected 16..4096 px, got 8"), std::string::npos) << why;
}

TEST(Endpoints, PreviewIsThePortPlusOneAndWildcardsBecomeTheHostName) {
  EXPECT_EQ(remote::PreviewEndpoint("tcp://pi-zone3:5560"), "tcp://pi-zone3:5561");
  EXPECT_EQ(remote::PreviewEndpoint("tcp://*:5560"), "tcp://*:5561");
  EXPECT_EQ(remote::PreviewEndpoint("tcp://h:65535"), "");
  EXPECT_EQ(remote::PreviewEndpoint("tcp://h"), "");
  EXPECT_EQ(remote::PreviewEndpoint("tcp://:5560"), "");
  EXPECT_EQ(remote::PreviewEndpoint("tcp://h:55x"), "");
  EXPECT_EQ(AdvertisedEndpoint("tcp://*:5560", "pi-zone3"), "tcp://pi-zone3:5560");
  EXPECT_EQ(AdvertisedEndpoint("tcp://0.0.0.0:5560", "pi-zone3"), "tcp://pi-zone3:5560");
  EXPECT_EQ(AdvertisedEndpoint("tcp://10.0.0.5:5560", "pi-zone3"), "tcp://10.0.0.5:5560");
  EXPECT_FALSE(HostName().empty());
}

TEST(CameraServer, FrameRoundTripIsBitExactPng) {
  auto server = StartOnFreePort(Options());
  ASSERT_TRUE(server);
  Offerer offerer(server.get(), 1, milliseconds(5));
  remote::CameraClient client({server->endpoint(), 2.0});
  std::string why;
  uint64_t after = 0;
  for (int i = 0; i < 3; ++i) {
    const auto f = client.Grab(after, &why);
    ASSERT_TRUE(f) << why;
    EXPECT_GT(f->seq, after);
    EXPECT_EQ(f->node_id, "zone7");
    EXPECT_EQ(f->t_capture_ns, static_cast<int64_t>(f->seq) * 1000);
    ASSERT_EQ(f->gray.type(), CV_8UC1);
    const cv::Mat truth = NoiseFrame(f->seq);
    ASSERT_EQ(f->gray.size(), truth.size());
    EXPECT_EQ(cv::norm(f->gray, truth, cv::NORM_INF), 0) << "frame " << f->seq << " is not bit-exact";
    after = f->seq;
  }
  EXPECT_EQ(server->counters().frame_replies, 3u);
}

TEST(CameraServer, GrabWaitsForAFrameAfterTheGivenSeq) {
  auto server = StartOnFreePort(Options());
  ASSERT_TRUE(server);
  std::atomic<bool> stop{false};
  // Frame 5 over and over for 0.4 s, then frame 6.
  std::thread loop([&] {
    const int64_t t0 = util::MonotonicNs();
    while (!stop) {
      pipeline::Frame f;
      f.seq = SecondsSince(t0) < 0.4 ? 5 : 6;
      f.gray = NoiseFrame(f.seq);
      server->Offer(f, nullptr);
      std::this_thread::sleep_for(milliseconds(10));
    }
  });
  remote::CameraClient client({server->endpoint(), 3.0});
  std::string why;
  const int64_t t0 = util::MonotonicNs();
  const auto f = client.Grab(5, &why);
  const double waited = SecondsSince(t0);
  stop = true;
  loop.join();
  ASSERT_TRUE(f) << why;
  EXPECT_EQ(f->seq, 6u);
  EXPECT_GT(waited, 0.3) << "answered before frame 6 existed";
  EXPECT_EQ(cv::norm(f->gray, NoiseFrame(6), cv::NORM_INF), 0);
}

TEST(CameraServer, NoFrameWithinTheWaitIsAnErrorReplyAndServingGoesOn) {
  auto server = StartOnFreePort(Options());
  ASSERT_TRUE(server);
  remote::CameraClient client({server->endpoint(), 0.4});
  std::string why;
  const int64_t t0 = util::MonotonicNs();
  EXPECT_FALSE(client.Grab(0, &why));
  EXPECT_LT(SecondsSince(t0), 0.45);
  EXPECT_NE(why.find("no frame after seq 0"), std::string::npos) << why;
  EXPECT_NE(why.find(server->endpoint()), std::string::npos) << why;
  EXPECT_EQ(server->counters().error_replies, 1u);
  Offerer offerer(server.get(), 1, milliseconds(5));
  const auto f = client.Grab(0, &why);
  EXPECT_TRUE(f) << why;
}

TEST(CameraClient, ATimeoutRecoversWhenTheNodeComesLater) {
  // A port pair nobody serves yet: find one by starting a server and stopping it.
  std::string endpoint;
  {
    auto probe = StartOnFreePort(Options());
    ASSERT_TRUE(probe);
    endpoint = probe->endpoint();
  }
  remote::CameraClient client({endpoint, 0.3});
  std::string why;
  const int64_t t0 = util::MonotonicNs();
  EXPECT_FALSE(client.Grab(0, &why));
  EXPECT_LT(SecondsSince(t0), 0.6);
  EXPECT_NE(why.find("no reply within 0.3 s"), std::string::npos) << why;
  // A REQ socket still waiting for the lost reply would refuse the next request; the client's
  // is a new one.
  CameraServerOptions o = Options();
  o.endpoint = endpoint;
  CameraServer server(o);
  Offerer offerer(&server, 1, milliseconds(5));
  std::optional<remote::RemoteFrame> f;
  for (int i = 0; i < 5 && !f; ++i) f = client.Grab(0, &why);
  ASSERT_TRUE(f) << why;
  EXPECT_EQ(cv::norm(f->gray, NoiseFrame(f->seq), cv::NORM_INF), 0);
}

// A REP socket on a free loopback port answering each request with the next of `replies`.
class FakeCameraNode {
 public:
  explicit FakeCameraNode(std::vector<messages::CameraReply> replies) : socket_(context_, zmq::socket_type::rep) {
    socket_.set(zmq::sockopt::linger, 0);
    socket_.bind("tcp://127.0.0.1:*");
    endpoint_ = socket_.get(zmq::sockopt::last_endpoint);
    thread_ = std::thread([this, replies] {
      for (const auto& r : replies) {
        zmq::message_t request;
        if (!socket_.recv(request, zmq::recv_flags::none)) return;
        socket_.send(zmq::buffer(wire::Encode(r)), zmq::send_flags::none);
      }
    });
  }
  ~FakeCameraNode() {
    context_.shutdown();
    thread_.join();
  }
  const std::string& endpoint() const { return endpoint_; }

 private:
  zmq::context_t context_;
  zmq::socket_t socket_;
  std::string endpoint_;
  std::thread thread_;
};

TEST(CameraClient, AReplysPngIsCheckedFromItsHeaderBeforeDecoding) {
  // A PNG over util::kMaxImagePixels (8200 x 8200, valid: OpenCV would decode it), and a small
  // one whose header disagrees with the reply's size: both refused without decoding.
  std::vector<uint8_t> big, small;
  ASSERT_TRUE(cv::imencode(".png", cv::Mat(8200, 8200, CV_8UC1, cv::Scalar(3)), big));
  ASSERT_TRUE(cv::imencode(".png", NoiseFrame(1), small));
  messages::CameraReply over, lying, fine;
  over.node_id = lying.node_id = fine.node_id = "zone7";
  over.seq = 1;
  over.image_width = over.image_height = 8200;
  over.png.assign(big.begin(), big.end());
  lying.seq = 2;
  lying.image_width = 640;
  lying.image_height = 480;
  lying.png.assign(small.begin(), small.end());
  fine = lying;
  fine.seq = 3;
  fine.image_width = 320;
  fine.image_height = 240;
  FakeCameraNode node({over, lying, fine});
  remote::CameraClient client({node.endpoint(), 5.0});
  std::string why;
  EXPECT_FALSE(client.Grab(0, &why));
  EXPECT_NE(why.find("frame 1: PNG of 8200x8200 px (67240000 pixels) exceeds the limit"), std::string::npos) << why;
  EXPECT_FALSE(client.Grab(0, &why));
  EXPECT_NE(why.find("frame 2: the PNG is 320x240 but the reply says 640x480"), std::string::npos) << why;
  const auto f = client.Grab(0, &why);
  ASSERT_TRUE(f) << why;
  EXPECT_EQ(cv::norm(f->gray, NoiseFrame(1), cv::NORM_INF), 0);
}

TEST(CameraServer, GarbageGetsAnErrorReplyAndServingGoesOn) {
  auto server = StartOnFreePort(Options());
  ASSERT_TRUE(server);
  zmq::context_t context;
  {
    zmq::socket_t req(context, zmq::socket_type::req);
    req.set(zmq::sockopt::linger, 0);
    req.set(zmq::sockopt::rcvtimeo, 2000);
    req.connect(server->endpoint());
    req.send(zmq::str_buffer("\xff\xfe not a request"), zmq::send_flags::none);
    zmq::message_t m;
    ASSERT_TRUE(req.recv(m, zmq::recv_flags::none)) << "no reply to garbage";
    std::string why;
    const auto reply = wire::DecodeCameraReply(m.to_string(), &why);
    ASSERT_TRUE(reply) << why;
    EXPECT_NE(reply->error.find("malformed request"), std::string::npos) << reply->error;
    EXPECT_EQ(reply->node_id, "zone7");
  }
  {
    // A peer that skips the REQ envelope and sends three parts.
    zmq::socket_t dealer(context, zmq::socket_type::dealer);
    dealer.set(zmq::sockopt::linger, 0);
    dealer.set(zmq::sockopt::rcvtimeo, 2000);
    dealer.connect(server->endpoint());
    dealer.send(zmq::str_buffer("a"), zmq::send_flags::sndmore);
    dealer.send(zmq::str_buffer("b"), zmq::send_flags::sndmore);
    dealer.send(zmq::str_buffer("c"), zmq::send_flags::none);
    zmq::message_t m;
    ASSERT_TRUE(dealer.recv(m, zmq::recv_flags::none)) << "no reply to a malformed envelope";
  }
  EXPECT_EQ(server->counters().bad_requests, 2u);
  Offerer offerer(server.get(), 1, milliseconds(5));
  remote::CameraClient client({server->endpoint(), 2.0});
  std::string why;
  EXPECT_TRUE(client.Grab(0, &why)) << why;
}

TEST(CameraServer, ZoneRequestAnswersTheFilesTextOrSaysCameraOnly) {
  auto server = StartOnFreePort(Options());
  ASSERT_TRUE(server);
  remote::CameraClient client({server->endpoint(), 2.0});
  std::string why;
  EXPECT_FALSE(client.Zone(&why));
  EXPECT_NE(why.find("camera-only"), std::string::npos) << why;
  server->SetZone("name: zone7\n", "floor_tags: []\n");
  const auto zone = client.Zone(&why);
  ASSERT_TRUE(zone) << why;
  EXPECT_EQ(zone->node_id, "zone7");
  EXPECT_EQ(zone->zone_yaml, "name: zone7\n");
  EXPECT_EQ(zone->field_yaml, "floor_tags: []\n");
}

TEST(CameraServer, PreviewOnlyWhileSubscribedAndAtMostPreviewFps) {
  CameraServerOptions o = Options();
  o.preview_fps = 2;
  auto server = StartOnFreePort(o);
  ASSERT_TRUE(server);
  Offerer offerer(server.get(), 1, milliseconds(10));
  std::this_thread::sleep_for(milliseconds(400));
  EXPECT_EQ(server->counters().previews, 0u) << "published with nobody subscribed";
  EXPECT_EQ(server->counters().frames_copied, 0u) << "copied frames nobody asked for";
  std::vector<double> arrivals;
  {
    remote::PreviewSubscriber sub(server->endpoint());
    const int64_t t0 = util::MonotonicNs();
    std::string why;
    while (SecondsSince(t0) < 1.7) {
      if (sub.Next(100, &why)) arrivals.push_back(SecondsSince(t0));
    }
  }
  ASSERT_GE(arrivals.size(), 2u);
  EXPECT_LE(arrivals.size(), 4u) << "more than 2 previews a second";
  for (size_t i = 1; i < arrivals.size(); ++i) EXPECT_GT(arrivals[i] - arrivals[i - 1], 0.4) << "preview " << i;
  // The subscriber is gone: publishing stops.
  std::this_thread::sleep_for(milliseconds(200));
  const uint64_t after = server->counters().previews;
  std::this_thread::sleep_for(milliseconds(1000));
  EXPECT_LE(server->counters().previews, after + 1);
  EXPECT_FALSE(server->previewing());
}

TEST(CameraServer, PreviewOutlinesAreTheFramesDetectionsInFullSizePixels) {
  CameraServerOptions o = Options();
  o.preview_width = 160;
  auto server = StartOnFreePort(o);
  ASSERT_TRUE(server);
  pipeline::ZoneFrameResult result;
  pipeline::RobotDetection robot;
  robot.tag = 3;
  robot.detection.id = 3;
  robot.detection.center = Eigen::Vector2d(20, 30);
  robot.detection.corners = {Eigen::Vector2d(10.25, 20.5), Eigen::Vector2d(30.125, 20.5), Eigen::Vector2d(30, 40),
                             Eigen::Vector2d(10, 40.75)};
  result.robots.push_back(robot);
  vision::TagDetection floor;
  floor.id = 11;
  floor.center = Eigen::Vector2d(125, 225);
  floor.corners = {Eigen::Vector2d(100.5, 200), Eigen::Vector2d(150, 200.25), Eigen::Vector2d(150, 250),
                   Eigen::Vector2d(100, 250)};
  result.known_detections.push_back(floor);
  Offerer offerer(server.get(), 1, milliseconds(10), &result);
  remote::PreviewSubscriber sub(server->endpoint());
  std::string why;
  std::optional<remote::PreviewFrame> p;
  for (int i = 0; i < 30 && !p; ++i) p = sub.Next(100, &why);
  ASSERT_TRUE(p) << why;
  EXPECT_EQ(p->preview.node_id, "zone7");
  EXPECT_EQ(p->preview.image_width, 320u);
  EXPECT_EQ(p->preview.image_height, 240u);
  EXPECT_EQ(p->image.cols, 160);
  EXPECT_EQ(p->image.rows, 120);
  ASSERT_EQ(p->preview.tags.size(), 2u);
  const auto& t0 = p->preview.tags[0];
  EXPECT_EQ(t0.tag, 3);
  EXPECT_TRUE(t0.robot);
  const auto& t1 = p->preview.tags[1];
  EXPECT_EQ(t1.tag, 11);
  EXPECT_FALSE(t1.robot);
  ASSERT_EQ(t0.corners_px.size(), 8u);
  ASSERT_EQ(t1.corners_px.size(), 8u);
  for (int k = 0; k < 4; ++k) {
    EXPECT_EQ(t0.corners_px[2 * k], robot.detection.corners[k].x());
    EXPECT_EQ(t0.corners_px[2 * k + 1], robot.detection.corners[k].y());
    EXPECT_EQ(t1.corners_px[2 * k], floor.corners[k].x());
    EXPECT_EQ(t1.corners_px[2 * k + 1], floor.corners[k].y());
  }
  // The JPEG is the frame, scaled: close to the noise frame's mean grey.
  EXPECT_NEAR(cv::mean(p->image)[0], cv::mean(NoiseFrame(p->preview.seq))[0], 8);
}

}  // namespace
}  // namespace birdseye::node
