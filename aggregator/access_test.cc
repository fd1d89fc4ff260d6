#include "aggregator/access.h"

#include <gtest/gtest.h>

#include "core/wire/wire.h"

namespace birdseye::aggregator {
namespace {

std::string ReasonOf(const std::string& identity, const std::string& kind, const std::string& name) {
  const auto r = CheckAccess(Sender{identity}, kind, name);
  return r ? r->reason : "admitted";
}

TEST(Access, EachRoleSendsOnlyItsOwnMessages) {
  EXPECT_EQ(ReasonOf("", "frame", "zone1"), "admitted") << "keys off: anyone";
  EXPECT_EQ(ReasonOf("nodes/zone1", "frame", "zone1"), "admitted");
  EXPECT_EQ(ReasonOf("nodes/zone1", "status", "zone1"), "admitted");
  EXPECT_EQ(ReasonOf("nodes/zone1", "ping", "zone1"), "admitted");
  EXPECT_EQ(ReasonOf("nodes/zone1", "site", "zone1"), "admitted");
  EXPECT_EQ(ReasonOf("robots/r1", "belief", "r1"), "admitted");
  EXPECT_EQ(ReasonOf("nodes/zone1", "frame", "zone2"), "identity_mismatch");
  EXPECT_EQ(ReasonOf("nodes/zone1", "site", "zone2"), "identity_mismatch");
  EXPECT_EQ(ReasonOf("nodes/zone1", "ping", "zone2"), "identity_mismatch");
  EXPECT_EQ(ReasonOf("robots/r1", "belief", "r2"), "identity_mismatch");
  EXPECT_EQ(ReasonOf("robots/zone1", "frame", "zone1"), "role") << "a robot key named like the node";
  EXPECT_EQ(ReasonOf("nodes/r1", "belief", "r1"), "role");
  EXPECT_EQ(ReasonOf("robots/r1", "ping", "r1"), "role");
  for (const std::string kind : {"frame", "status", "belief", "ping", "site"}) {
    EXPECT_EQ(ReasonOf("viewers/v", kind, "v"), "role") << kind;
  }
  EXPECT_EQ(ReasonOf("nodes", "frame", ""), "role") << "not ROLE/NAME";
  EXPECT_EQ(CheckAccess(RevokedSender("nodes/zone1"), "frame", "zone1")->reason, "revoked");
}

field::FieldLayout Layout() {
  field::FieldLayout f;
  f.robots.push_back({"r1", 100, 0.1, 0.12, 0, 0.09});
  return f;
}

std::string Frame(const std::string& node) {
  messages::ZoneFrame f;
  f.node_id = node;
  f.t_capture_ns = f.t_sent_ns = 1'000'000'000;
  messages::Detection d;
  d.tag = 100;
  d.robot = "r1";
  d.x = 1;
  d.y = 1;
  d.cov_xy = Eigen::Matrix2d::Identity() * 1e-6;
  d.yaw_var = 1e-4;
  f.detections.push_back(d);
  return wire::Encode(f);
}

TEST(Access, TheRouterRefusesCountsAndNeitherRecordsNorPublishes) {
  int recorded = 0, published = 0;
  IngestSinks sinks;
  sinks.record = [&](const std::string&, wire::SchemaId, int64_t, int64_t, const std::string&) { ++recorded; };
  sinks.publish = [&](const std::string&, const std::string&) { ++published; };
  IngestRouter router(Layout(), AggregatorOptions{}, IngestRouterOptions{}, sinks);
  router.Handle(wire::kTopicFrame, Frame("zone1"), 1'000'000'000, Sender{"nodes/zone2"});
  router.Handle(wire::kTopicFrame, Frame("zone1"), 1'000'000'000, Sender{"robots/r1"});
  messages::Belief b;
  b.robot = "r1";
  router.Handle(wire::kTopicBelief, wire::Encode(b), 1'000'000'000, Sender{"robots/r2"});
  messages::NodeStatus s;
  s.node_id = "zone1";
  router.Handle(wire::kTopicStatus, wire::Encode(s), 1'000'000'000, Sender{"viewers/v"});
  EXPECT_FALSE(router.HandlePing(wire::Encode(wire::Ping{"zone1", 1, 5, 0, 0}), 1'000'000'000, 1'000'000'001, Sender{"nodes/zone2"}));
  EXPECT_EQ(recorded, 0);
  EXPECT_EQ(published, 0);
  auto summary = router.summary();
  EXPECT_EQ(summary.frames, 0u);
  EXPECT_EQ(summary.beliefs, 0u);
  EXPECT_EQ(summary.statuses, 0u);
  EXPECT_EQ(summary.pings, 0u);
  EXPECT_EQ(summary.refused["identity_mismatch"], 3u);
  EXPECT_EQ(summary.refused["role"], 2u);
  EXPECT_TRUE(router.node_statuses().empty());
  // The node's own key: fused, recorded and published as with keys off.
  router.Handle(wire::kTopicFrame, Frame("zone1"), 1'000'000'000, Sender{"nodes/zone1"});
  EXPECT_TRUE(router.HandlePing(wire::Encode(wire::Ping{"zone1", 2, 5, 0, 0}), 1'000'000'000, 1'000'000'001, Sender{"nodes/zone1"}));
  EXPECT_EQ(router.summary().frames, 1u);
  EXPECT_EQ(router.summary().pings, 1u);
  EXPECT_GT(recorded, 0);
}

}  // namespace
}  // namespace birdseye::aggregator
