// The site folder and its socket: files served only once they load, a broken edit refused with
// the old version kept, unknown nodes and malformed requests answered with errors.
#include "aggregator/site_server.h"

#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include <gtest/gtest.h>
#include <zmq.hpp>

#include "aggregator/access.h"
#include "aggregator/aggregator.h"
#include "core/field/field_layout.h"
#include "core/vision/zone.h"
#include "core/wire/wire.h"

namespace birdseye::aggregator {
namespace {

namespace fs = std::filesystem;

std::string Read(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

void Write(const fs::path& p, const std::string& text) {
  fs::create_directories(p.parent_path());
  std::ofstream(p, std::ios::binary) << text;
}

// A site folder made from the example files: field.yaml and zones/zone1.yaml.
struct Site {
  Site() : dir(fs::temp_directory_path() / ("site_server_test_" + std::to_string(::getpid()) + "_" + std::to_string(counter++))) {
    fs::remove_all(dir);
    field = Read("deploy/examples/field.yaml");
    zone = Read("deploy/examples/zone1.yaml");
    EXPECT_FALSE(field.empty() || zone.empty()) << "run from the repository root";
    Write(dir / "field.yaml", field);
    Write(dir / "zones/zone1.yaml", zone);
  }
  ~Site() { fs::remove_all(dir); }
  static inline int counter = 0;
  fs::path dir;
  std::string field, zone;
};

// The example zone with its camera moved along x by dx_m (the file's translation edited).
std::string MovedZone(const fs::path& path, double dx_m) {
  vision::Zone z = vision::LoadZone(path.string());
  z.polygon_from_camera.translation().x() += dx_m;
  z.calibration_id = vision::CalibrationId(z);
  const fs::path out = path.parent_path() / ".moved.tmp";
  vision::SaveZone(out.string(), z);
  const std::string text = Read(out);
  fs::remove(out);
  return text;
}

// The example zone with a rotation that is not one (LoadZone refuses it).
std::string BrokenZone(const std::string& zone) {
  const auto at = zone.find("rotation: [0.99992007545626393");
  EXPECT_NE(at, std::string::npos);
  std::string broken = zone;
  broken.replace(at, std::string("rotation: [0.99992007545626393").size(), "rotation: [3.5");
  return broken;
}

TEST(SiteFolder, ServesTheFieldAndTheNodesZoneWithARevision) {
  Site site;
  SiteFolder folder(site.dir.string());
  EXPECT_TRUE(folder.Scan(1).empty());
  const messages::SiteReply reply = folder.Answer({"zone1", ""});
  EXPECT_EQ(reply.error, "");
  EXPECT_FALSE(reply.unchanged);
  EXPECT_EQ(reply.revision.size(), 16u);
  ASSERT_EQ(reply.files.size(), 2u);
  EXPECT_EQ(reply.files[0].path, "field.yaml");
  EXPECT_EQ(reply.files[0].content, site.field);
  EXPECT_EQ(reply.files[1].path, "zones/zone1.yaml");
  EXPECT_EQ(reply.files[1].content, site.zone);
  EXPECT_EQ(folder.Revision("zone1"), reply.revision);
  EXPECT_EQ(folder.field_content(), site.field);
}

TEST(SiteFolder, SaysUnchangedWhenTheNodeHasTheRevision) {
  Site site;
  SiteFolder folder(site.dir.string());
  folder.Scan(1);
  const std::string revision = folder.Revision("zone1");
  const messages::SiteReply reply = folder.Answer({"zone1", revision});
  EXPECT_TRUE(reply.unchanged);
  EXPECT_TRUE(reply.files.empty());
  EXPECT_EQ(reply.revision, revision);
  EXPECT_EQ(reply.error, "");
}

TEST(SiteFolder, TellsChangesByContentNotByModificationTime) {
  Site site;
  SiteFolder folder(site.dir.string());
  folder.Scan(1);
  const std::string before = folder.Revision("zone1");
  const fs::path zone = site.dir / "zones/zone1.yaml";
  const auto mtime = fs::last_write_time(zone);
  // Rewritten with the same bytes: the same revision.
  Write(zone, site.zone);
  EXPECT_TRUE(folder.Scan(2).empty());
  EXPECT_EQ(folder.Revision("zone1"), before);
  // New bytes with the old modification time (a copy that keeps times): a new revision.
  Write(zone, MovedZone(zone, 0.05));
  fs::last_write_time(zone, mtime);
  EXPECT_TRUE(folder.Scan(3).empty());
  EXPECT_NE(folder.Revision("zone1"), before);
}

TEST(SiteFolder, RefusesABrokenEditOnceAndKeepsServingTheLastGoodVersion) {
  Site site;
  SiteFolder folder(site.dir.string());
  folder.Scan(1);
  const std::string good = folder.Revision("zone1");
  const fs::path zone = site.dir / "zones/zone1.yaml";
  Write(zone, BrokenZone(site.zone));
  const auto events = folder.Scan(2);
  ASSERT_EQ(events.size(), 1u);
  EXPECT_EQ(events[0].kind, messages::EventKind::kConfigRefused);
  EXPECT_EQ(events[0].subject, "zones/zone1.yaml");
  EXPECT_EQ(events[0].t_ns, 2);
  EXPECT_NE(events[0].detail.find(zone.string()), std::string::npos) << events[0].detail;
  EXPECT_NE(events[0].detail.find("polygon_from_camera.rotation"), std::string::npos) << events[0].detail;
  // The old version is still served, and the same bad content is not reported again.
  EXPECT_EQ(folder.Revision("zone1"), good);
  const messages::SiteReply reply = folder.Answer({"zone1", ""});
  ASSERT_EQ(reply.files.size(), 2u);
  EXPECT_EQ(reply.files[1].content, site.zone);
  EXPECT_TRUE(folder.Scan(3).empty());
  // Another bad content is another event.
  Write(zone, "camera: [not, a, map]\n");
  ASSERT_EQ(folder.Scan(4).size(), 1u);
  EXPECT_EQ(folder.Revision("zone1"), good);
}

TEST(SiteFolder, ServesAFixedFileAgain) {
  Site site;
  SiteFolder folder(site.dir.string());
  folder.Scan(1);
  const std::string first = folder.Revision("zone1");
  const fs::path zone = site.dir / "zones/zone1.yaml";
  Write(zone, BrokenZone(site.zone));
  EXPECT_EQ(folder.Scan(2).size(), 1u);
  Write(zone, site.zone);  // fixed back: the first revision again
  EXPECT_TRUE(folder.Scan(3).empty());
  EXPECT_EQ(folder.Revision("zone1"), first);
  Write(zone, BrokenZone(site.zone));
  EXPECT_EQ(folder.Scan(4).size(), 1u) << "the same bad content after a good one is reported again";
  // Fixed with new content: that is served.
  Write(site.dir / "good.tmp", site.zone);
  const std::string moved = MovedZone(site.dir / "good.tmp", 0.05);
  Write(zone, moved);
  EXPECT_TRUE(folder.Scan(5).empty());
  EXPECT_NE(folder.Revision("zone1"), first);
  const messages::SiteReply reply = folder.Answer({"zone1", first});
  ASSERT_EQ(reply.files.size(), 2u);
  EXPECT_EQ(reply.files[1].content, moved);
}

TEST(SiteFolder, RefusesABrokenFieldAndNamesIt) {
  Site site;
  SiteFolder folder(site.dir.string());
  folder.Scan(1);
  const std::string good = folder.Revision("zone1");
  std::string feet = site.field;
  feet.replace(feet.find("units: m"), 8, "units: ft");
  Write(site.dir / "field.yaml", feet);
  const auto events = folder.Scan(2);
  ASSERT_EQ(events.size(), 1u);
  EXPECT_EQ(events[0].subject, "field.yaml");
  EXPECT_NE(events[0].detail.find("units"), std::string::npos) << events[0].detail;
  EXPECT_EQ(folder.Revision("zone1"), good);
  EXPECT_EQ(folder.field_content(), site.field);
}

TEST(SiteFolder, AnswersAnUnknownNodeWithTheMissingFile) {
  Site site;
  SiteFolder folder(site.dir.string());
  folder.Scan(1);
  const messages::SiteReply reply = folder.Answer({"zone7", ""});
  EXPECT_EQ(reply.error, "no zones/zone7.yaml in " + site.dir.string());
  EXPECT_TRUE(reply.files.empty());
  EXPECT_EQ(reply.revision, "");
  EXPECT_NE(folder.Answer({"../zone1", ""}).error, "");
  EXPECT_NE(folder.Answer({"", ""}).error, "");
  // A zone that never loaded is named with why.
  Write(site.dir / "zones/zone8.yaml", "name: zone8\n");
  EXPECT_EQ(folder.Scan(2).size(), 1u);
  const std::string error = folder.Answer({"zone8", ""}).error;
  EXPECT_NE(error.find("zones/zone8.yaml"), std::string::npos) << error;
  EXPECT_NE(error.find("camera"), std::string::npos) << error;
  // A zone file removed is no longer served.
  fs::remove(site.dir / "zones/zone1.yaml");
  folder.Scan(3);
  EXPECT_NE(folder.Answer({"zone1", ""}).error, "");
}

TEST(SiteEndpoint, DefaultsToTheListenPortPlusThree) {
  EXPECT_EQ(DefaultSiteEndpoint("tcp://*:5555"), "tcp://*:5558");
  EXPECT_EQ(DefaultSiteEndpoint("tcp://10.0.0.2:7000"), "tcp://10.0.0.2:7003");
  EXPECT_EQ(DefaultSiteEndpoint("ipc:///tmp/x"), "");
  EXPECT_EQ(DefaultSiteEndpoint("tcp://*:65534"), "");
  SiteServerOptions o;
  std::string why;
  EXPECT_TRUE(o.Check(&why)) << why;
  o.dir = "/nonexistent/site";
  EXPECT_FALSE(o.Check(&why));
  EXPECT_NE(why.find("--site"), std::string::npos) << why;
}

// One request over the socket and its reply, or nullopt after 3 s.
std::optional<std::string> Ask(zmq::socket_t* s, const std::string& bytes, SiteServer* server) {
  s->send(zmq::buffer(bytes), zmq::send_flags::none);
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(3);
  while (std::chrono::steady_clock::now() < until) {
    server->HandleRequests();
    zmq::message_t reply;
    if (s->recv(reply, zmq::recv_flags::dontwait)) return reply.to_string();
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  return std::nullopt;
}

TEST(SiteServer, AnswersRequestsAndCountsMalformedOnesWithoutFailing) {
  Site site;
  zmq::context_t context;
  SiteServerOptions o;
  o.dir = site.dir.string();
  o.endpoint = "tcp://127.0.0.1:*";
  SiteServer server(&context, o, "tcp://*:5555", 1);
  EXPECT_TRUE(server.initial_events().empty());
  for (const auto type : {zmq::socket_type::dealer, zmq::socket_type::req}) {
    zmq::socket_t client(context, type);
    client.set(zmq::sockopt::linger, 0);
    client.connect(server.endpoint());
    std::string why;
    const auto bytes = Ask(&client, wire::Encode(messages::SiteRequest{"zone1", ""}), &server);
    ASSERT_TRUE(bytes);
    const auto reply = wire::DecodeSiteReply(*bytes, &why);
    ASSERT_TRUE(reply) << why;
    EXPECT_EQ(reply->files.size(), 2u);
    EXPECT_EQ(reply->revision, server.folder().Revision("zone1"));
    const uint64_t malformed = server.stats().malformed;
    const auto bad = Ask(&client, std::string("\xff\xff\xff garbage", 12), &server);
    ASSERT_TRUE(bad);
    const auto refused = wire::DecodeSiteReply(*bad, &why);
    ASSERT_TRUE(refused) << why;
    EXPECT_NE(refused->error.find("malformed"), std::string::npos) << refused->error;
    EXPECT_EQ(server.stats().malformed, malformed + 1);
  }
  EXPECT_EQ(server.stats().served, 2u);
}

TEST(SiteServer, RefusesASenderTheReceiveLoopMarksRevoked) {
  Site site;
  zmq::context_t context;
  SiteServerOptions o;
  o.dir = site.dir.string();
  o.endpoint = "tcp://127.0.0.1:*";
  bool revoked = false;
  // As the aggregator's loop marks a peer whose key left --authorized (or was replaced).
  o.sender_of = [&revoked](const zmq::message_t&) { return revoked ? RevokedSender("nodes/zone1") : Sender{"nodes/zone1"}; };
  SiteServer server(&context, o, "tcp://*:5555", 1);
  zmq::socket_t client(context, zmq::socket_type::dealer);
  client.set(zmq::sockopt::linger, 0);
  client.connect(server.endpoint());
  std::string why;
  auto ask = [&] {
    const auto bytes = Ask(&client, wire::Encode(messages::SiteRequest{"zone1", ""}), &server);
    EXPECT_TRUE(bytes);
    const auto reply = bytes ? wire::DecodeSiteReply(*bytes, &why) : std::nullopt;
    EXPECT_TRUE(reply) << why;
    return reply.value_or(messages::SiteReply{});
  };
  EXPECT_EQ(ask().files.size(), 2u);
  revoked = true;
  const messages::SiteReply refused = ask();
  EXPECT_TRUE(refused.files.empty());
  EXPECT_NE(refused.error.find("refused"), std::string::npos) << refused.error;
  EXPECT_EQ(server.stats().denied, 1u);
}

TEST(SiteServer, ReportsFilesRefusedAtStart) {
  Site site;
  Write(site.dir / "zones/zone2.yaml", "name: [\n");
  zmq::context_t context;
  SiteServerOptions o;
  o.dir = site.dir.string();
  o.endpoint = "tcp://127.0.0.1:*";
  SiteServer server(&context, o, "tcp://*:5555", 1);
  ASSERT_EQ(server.initial_events().size(), 1u);
  EXPECT_EQ(server.initial_events()[0].subject, "zones/zone2.yaml");
  EXPECT_TRUE(server.Tick(2).empty()) << "not due: the folder is checked every scan_period_s";
}

TEST(SiteEvents, TheAggregatorReportsANodesNewConfigErrorAndNewRevisionOnce) {
  Aggregator aggregator(field::LoadFieldLayout("deploy/examples/field.yaml"), AggregatorOptions{});
  messages::NodeStatus st;
  st.node_id = "zone3";
  st.config_source = "site";
  st.site_revision = "r1";
  auto events = aggregator.FeedStatus(st, 10);
  ASSERT_EQ(events.size(), 1u);
  EXPECT_EQ(events[0].kind, messages::EventKind::kConfigApplied);
  EXPECT_EQ(events[0].subject, "zone3");
  EXPECT_EQ(events[0].detail, "r1");
  EXPECT_TRUE(aggregator.FeedStatus(st, 20).empty()) << "the same revision again";
  st.config_error = "site zones/zone3.yaml: polygon_from_camera.rotation: is not a rotation matrix";
  events = aggregator.FeedStatus(st, 30);
  ASSERT_EQ(events.size(), 1u);
  EXPECT_EQ(events[0].kind, messages::EventKind::kConfigRefused);
  EXPECT_EQ(events[0].subject, "zone3");
  EXPECT_EQ(events[0].detail, st.config_error);
  EXPECT_TRUE(aggregator.FeedStatus(st, 40).empty()) << "the same error again";
  const messages::WorldState w = aggregator.Tick(50, nullptr);
  ASSERT_EQ(w.zones.size(), 1u);
  EXPECT_EQ(w.zones[0].config_error, st.config_error);
  st.config_error.clear();
  st.site_revision = "r2";
  events = aggregator.FeedStatus(st, 60);
  ASSERT_EQ(events.size(), 1u);
  EXPECT_EQ(events[0].kind, messages::EventKind::kConfigApplied);
  EXPECT_EQ(events[0].detail, "r2");
}

}  // namespace
}  // namespace birdseye::aggregator
