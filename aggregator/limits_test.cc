#include "aggregator/limits.h"

#include <cmath>
#include <functional>
#include <limits>
#include <vector>

#include <gtest/gtest.h>

namespace birdseye::aggregator {
namespace {

constexpr int64_t kS = 1'000'000'000;

TEST(Limits, NamesAreBoundedInLengthAndCharacters) {
  EXPECT_TRUE(IsGoodName("zone1", 64));
  EXPECT_TRUE(IsGoodName("robot_A-2.v", 64));
  EXPECT_TRUE(IsGoodName(std::string(64, 'a'), 64));
  EXPECT_FALSE(IsGoodName(std::string(65, 'a'), 64));
  EXPECT_FALSE(IsGoodName("", 64));
  EXPECT_FALSE(IsGoodName("zone 1", 64));
  EXPECT_FALSE(IsGoodName("zone/1", 64));
  EXPECT_FALSE(IsGoodName("zone\n1", 64));
  EXPECT_FALSE(IsGoodName(std::string("a\0b", 3), 64));
  EXPECT_FALSE(IsGoodName("z\xc3\xa9", 64));  // no UTF-8 beyond ASCII
}

TEST(Limits, APrintableEchoNeverExceedsItsLength) {
  EXPECT_EQ(Printable("zone1"), "zone1");
  EXPECT_EQ(Printable("a\nb\x01"), "a?b?");
  EXPECT_EQ(Printable(std::string(1 << 20, 'x'), 40), std::string(40, 'x') + "...");
}

TEST(Limits, ABadNameIsRefusedWithAShortDetail) {
  IngestLimits limits;
  messages::ZoneFrame f;
  f.node_id = std::string(1 << 20, 'n');  // a 1 MiB node id
  const auto r = CheckFrame(f, limits);
  ASSERT_TRUE(r);
  EXPECT_EQ(r->reason, "bad_name");
  EXPECT_LT(r->detail.size(), 200u) << r->detail;
  f.node_id = "zone1";
  EXPECT_FALSE(CheckFrame(f, limits));
  f.detections.emplace_back().robot = "r1; rm -rf";
  EXPECT_EQ(CheckFrame(f, limits)->reason, "bad_name");
}

TEST(Limits, FramesWithTooManyDetectionsOrTagsAreRefused) {
  IngestLimits limits;
  limits.max_detections = 4;
  limits.max_known_tags = 8;
  messages::ZoneFrame f;
  f.node_id = "a";
  f.detections.resize(4);
  f.known_tags.resize(8);
  EXPECT_FALSE(CheckFrame(f, limits));
  f.detections.resize(5);
  EXPECT_EQ(CheckFrame(f, limits)->reason, "too_many_detections");
  f.detections.resize(4);
  f.known_tags.resize(9);
  EXPECT_EQ(CheckFrame(f, limits)->reason, "too_many_tags");
}

TEST(Limits, DetectionsThatWouldPoisonAFilterAreRefused) {
  const IngestLimits limits;
  const double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
  auto with = [](auto change) {
    messages::ZoneFrame f;
    f.node_id = "a";
    auto& d = f.detections.emplace_back();
    d.cov_xy = Eigen::Matrix2d::Identity() * 1e-6;
    d.yaw_var = 1e-4;
    change(&d);
    return f;
  };
  EXPECT_FALSE(CheckFrame(with([](messages::Detection*) {}), limits));
  EXPECT_FALSE(CheckFrame(with([](messages::Detection* d) { d->cov_xy << 2e-6, 1e-6, 1e-6, 2e-6; }), limits));
  for (const auto& bad : std::vector<std::function<void(messages::Detection*)>>{
           [&](messages::Detection* d) { d->x = nan; },
           [&](messages::Detection* d) { d->y = inf; },
           [&](messages::Detection* d) { d->x = 1e300; },
           [&](messages::Detection* d) { d->yaw = nan; },
           [&](messages::Detection* d) { d->yaw_var = -1; },
           [&](messages::Detection* d) { d->cov_xy(0, 0) = nan; },
           [&](messages::Detection* d) { d->cov_xy(1, 1) = -1e-6; },
           [&](messages::Detection* d) { d->cov_xy << 1e-6, 5e-6, 5e-6, 1e-6; },  // not positive semi-definite
           [&](messages::Detection* d) { d->cov_xy << 1e-6, 1e-7, -1e-7, 1e-6; },  // not symmetric
       }) {
    const auto r = CheckFrame(with(bad), limits);
    ASSERT_TRUE(r);
    EXPECT_EQ(r->reason, "bad_value");
  }
}

TEST(Limits, ADetectionsOwnInstantStaysWithinItsFramesReadoutAndExposure) {
  const IngestLimits limits;
  messages::ZoneFrame f;
  f.node_id = "a";
  f.t_capture_ns = 1'800'000'000'000'000'000;
  auto& d = f.detections.emplace_back();
  d.cov_xy = Eigen::Matrix2d::Identity() * 1e-6;
  d.yaw_var = 1e-4;
  for (const int64_t ok : {int64_t{0}, f.t_capture_ns, f.t_capture_ns + 27'000'000, f.t_capture_ns + kMaxDetectionDelayNs}) {
    d.t_capture_ns = ok;
    EXPECT_FALSE(CheckFrame(f, limits)) << ok;
  }
  // An hour ahead (the frame-time attack of issue 12 moved into the detection), or before the frame.
  for (const int64_t bad : {f.t_capture_ns + 3'600'000'000'000, f.t_capture_ns - 1, f.t_capture_ns + kMaxDetectionDelayNs + 1, int64_t{9'000'000'000'000'000'000}}) {
    d.t_capture_ns = bad;
    const auto r = CheckFrame(f, limits);
    ASSERT_TRUE(r) << bad;
    EXPECT_EQ(r->reason, "capture_time");
  }
  // A difference past int64 (a frame time far negative) is refused, not wrapped.
  f.t_capture_ns = -9'000'000'000'000'000'000;
  d.t_capture_ns = 9'000'000'000'000'000'000;
  ASSERT_TRUE(CheckFrame(f, limits));
  EXPECT_EQ(CheckFrame(f, limits)->reason, "capture_time");
}

TEST(Limits, StatusTextsAndBeliefsAreBounded) {
  IngestLimits limits;
  messages::NodeStatus s;
  s.node_id = "a";
  s.config_error = std::string(4096, 'e');
  EXPECT_FALSE(CheckStatus(s, limits));
  s.config_error += "e";
  EXPECT_EQ(CheckStatus(s, limits)->reason, "too_long");
  s.config_error.clear();
  s.node_id = "a b";
  EXPECT_EQ(CheckStatus(s, limits)->reason, "bad_name");

  messages::Belief b;
  b.robot = "r1";
  b.objects.resize(256);
  EXPECT_FALSE(CheckBelief(b, limits));
  b.objects.resize(257);
  EXPECT_EQ(CheckBelief(b, limits)->reason, "too_many_objects");
  b.objects.resize(1);
  b.objects[0].label = std::string(5000, 'l');
  EXPECT_EQ(CheckBelief(b, limits)->reason, "too_long");
  b.objects.clear();
  b.robot = std::string(100, 'r');
  EXPECT_EQ(CheckBelief(b, limits)->reason, "bad_name");
}

TEST(Limits, CaptureTimesOutsideTheWindowAreRefused) {
  const IngestLimits limits;  // +- 2 s
  const int64_t receipt = 1000 * kS;
  EXPECT_FALSE(CheckCaptureTime(receipt - 30'000'000, receipt, limits));
  EXPECT_FALSE(CheckCaptureTime(receipt - 2 * kS, receipt, limits));
  EXPECT_FALSE(CheckCaptureTime(receipt + 2 * kS, receipt, limits));
  EXPECT_EQ(CheckCaptureTime(receipt + 3600 * kS, receipt, limits)->reason, "capture_time");
  EXPECT_EQ(CheckCaptureTime(receipt - 2 * kS - 1'000'000, receipt, limits)->reason, "capture_time");
  EXPECT_EQ(CheckCaptureTime(0, receipt, limits)->reason, "capture_time");
}

TEST(Limits, AClockOffsetBeyondTheBoundIsRefusedAndThePreviousKept) {
  const IngestLimits limits;  // 5 s
  ClockOffsetGuard g;
  EXPECT_EQ(g.Report(-10 * kS, 0, limits)->reason, "clock_offset");
  EXPECT_FALSE(g.accepted());
  EXPECT_FALSE(g.Report(3'000'000, kS, limits));
  EXPECT_EQ(g.offset(), 3'000'000);
  EXPECT_FALSE(g.Report(3'500'000, 2 * kS, limits));  // drift within --max-clock-jump follows
  EXPECT_EQ(g.offset(), 3'500'000);
  EXPECT_EQ(g.Report(-10 * kS, 3 * kS, limits)->reason, "clock_offset");
  EXPECT_EQ(g.offset(), 3'500'000);
}

TEST(Limits, AForgerAlternatingWithTheRealNodeNeverMovesTheOffset) {
  const IngestLimits limits;  // jump 0.1 s, settle 10 s
  ClockOffsetGuard g;
  ASSERT_FALSE(g.Report(2'000'000, 0, limits));
  for (int k = 1; k < 600; ++k) {
    const int64_t t = k * kS / 2;
    if (k % 2) {
      EXPECT_TRUE(g.Report(-3 * kS, t, limits)) << "the forged -3 s at " << t * 1e-9 << " s";
    } else {
      EXPECT_FALSE(g.Report(2'000'000 + k * 1000, t, limits));
    }
    EXPECT_LT(std::abs(g.offset() - 2'000'000), 1'000'000);
  }
}

TEST(Limits, AClockThatReallySteppedIsFollowedAfterTheSettleTime) {
  const IngestLimits limits;  // jump 0.1 s, settle 10 s
  ClockOffsetGuard g;
  ASSERT_FALSE(g.Report(2'000'000, 0, limits));
  // The node's clock stepped by 1.5 s (NTP): its statuses say so once a second from t = 1 s on.
  for (int k = 1; k <= 10; ++k) {
    EXPECT_TRUE(g.Report(1'502'000'000 + k * 100, k * kS, limits)) << k;
    EXPECT_EQ(g.offset(), 2'000'000);
  }
  EXPECT_FALSE(g.Report(1'502'001'100, 11 * kS, limits));
  EXPECT_EQ(g.offset(), 1'502'001'100);
}

TEST(Limits, CheckNamesTheFlag) {
  IngestLimits limits;
  std::string why;
  EXPECT_TRUE(limits.Check(&why)) << why;
  limits.max_zones = 0;
  EXPECT_FALSE(limits.Check(&why));
  EXPECT_NE(why.find("--max-zones"), std::string::npos) << why;
  limits = {};
  limits.capture_window_s = std::nan("");
  EXPECT_FALSE(limits.Check(&why));
  EXPECT_NE(why.find("--capture-window"), std::string::npos) << why;
  limits = {};
  limits.max_clock_jump_s = 10;
  EXPECT_FALSE(limits.Check(&why));
  EXPECT_NE(why.find("--max-clock-jump"), std::string::npos) << why;
}

}  // namespace
}  // namespace birdseye::aggregator
