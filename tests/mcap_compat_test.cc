// birdseye's MCAP files read by the reference reader, @mcap/core (tests/js, installed by
// `quickstart.sh test`): a closed segment by both its stream and indexed readers, and a segment
// whose writer died (flushed chunks, no summary) by its stream reader, each with chunks
// compressed by zstd, lz4 and none, message for message and byte for byte as our own reader
// reads them; and every message type decoded by protobufjs through the schema embedded in the
// file alone, as Foxglove does.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <vector>

#include <google/protobuf/descriptor.h>
#include <google/protobuf/dynamic_message.h>
#include <google/protobuf/message.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "core/record/mcap.h"
#include "core/record/recorder.h"
#include "core/wire/foxglove.h"
#include "core/wire/schemas.h"
#include "core/wire/wire.h"

namespace birdseye {
namespace {

namespace fs = std::filesystem;

std::optional<nlohmann::json> RunScript(const std::string& script, const std::string& path, const std::string& flags = "") {
  FILE* p = popen(("node tests/js/" + script + " '" + path + "' " + flags + " 2>&1").c_str(), "r");
  if (!p) return std::nullopt;
  std::string out;
  char buf[4096];
  size_t n;
  while ((n = fread(buf, 1, sizeof(buf), p)) > 0) out.append(buf, n);
  pclose(p);
  try {
    return nlohmann::json::parse(out);
  } catch (const std::exception&) {
    ADD_FAILURE() << script << " printed: " << out;
    return std::nullopt;
  }
}

std::optional<nlohmann::json> CheckWithMcapCore(const std::string& path) { return RunScript("mcap_check.mjs", path); }

class McapCompat : public testing::Test {
 protected:
  void SetUp() override {
    if (!fs::exists("tests/js/node_modules/@mcap/core")) {
      GTEST_SKIP() << "@mcap/core is not installed (quickstart.sh test installs it into tests/js)";
    }
  }
  // A recorder writing one long segment into a fresh folder of that name under the test's
  // temporary folder; null (and a failure) when it cannot start.
  static std::unique_ptr<record::Recorder> StartRecorder(const std::string& name,
                                                        record::Compression compression = record::Compression::kZstd) {
    const std::string dir = testing::TempDir() + name;
    fs::remove_all(dir);
    record::RecorderOptions o;
    o.dir = dir;
    o.segment_seconds = 100;
    o.mcap.compression = compression;
    auto r = std::make_unique<record::Recorder>(o);
    std::string why;
    if (!r->Start(&why)) {
      ADD_FAILURE() << dir << ": " << why;
      return nullptr;
    }
    return r;
  }
};

// The channel of a birdseye message type, its schema from core/wire.
int AddWireChannel(record::Recorder* r, const std::string& topic, wire::SchemaId type) {
  const auto s = wire::SchemaFor(type);
  return r->AddChannel(topic, s.name, s.encoding, s.data);
}

// 10 s of a world at 30 Hz, its robot's pose, and the /map scene every second: 610 messages on
// three channels.
void WriteWorld(record::Recorder* r) {
  const int world = AddWireChannel(r, wire::kTopicWorld, wire::SchemaId::kWorldState);
  const int pose = AddWireChannel(r, "/robots/r1/pose", wire::SchemaId::kPoseInFrame);
  const int scene = AddWireChannel(r, "/map", wire::SchemaId::kSceneUpdate);
  messages::WorldState w;
  messages::Track t;
  t.robot = "r1";
  field::FieldLayout layout;
  layout.width = 3;
  layout.length = 2;
  for (int64_t i = 0; i < 300; ++i) {
    const int64_t ns = 1'700'000'000'000'000'000 + i * 33'333'333;
    t.x = 0.01 * i;
    w.t_ns = ns;
    w.seq = i;
    w.tracks = {t};
    r->Write(world, ns, ns, wire::Encode(w));
    r->Write(pose, ns, ns, wire::EncodePoseInFrame(t, ns));
    if (i % 30 == 0) r->Write(scene, ns, ns, wire::EncodeSceneUpdate(layout, w));
  }
}

std::string Base64(const std::string& bytes) {
  static const char* kAlphabet = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  for (size_t i = 0; i < bytes.size(); i += 3) {
    uint32_t v = static_cast<uint8_t>(bytes[i]) << 16;
    if (i + 1 < bytes.size()) v |= static_cast<uint8_t>(bytes[i + 1]) << 8;
    if (i + 2 < bytes.size()) v |= static_cast<uint8_t>(bytes[i + 2]);
    out += kAlphabet[(v >> 18) & 63];
    out += kAlphabet[(v >> 12) & 63];
    out += i + 1 < bytes.size() ? kAlphabet[(v >> 6) & 63] : '=';
    out += i + 2 < bytes.size() ? kAlphabet[v & 63] : '=';
  }
  return out;
}

// Our reader's messages of path as mcap_check.mjs --messages lists them: [topic, log time, base64].
nlohmann::json OurList(const std::string& path, bool expect_complete) {
  const auto c = record::ReadMcap(path);
  EXPECT_EQ(c.complete, expect_complete) << c.error;
  EXPECT_EQ(c.damaged_chunks, 0u) << c.damage;
  nlohmann::json list = nlohmann::json::array();
  for (const auto& m : c.messages) {
    list.push_back({c.channels.at(m.channel_id).topic, std::to_string(m.log_time_ns), Base64(m.data)});
  }
  return list;
}

class McapCompatCompression : public McapCompat, public testing::WithParamInterface<record::Compression> {};

TEST_P(McapCompatCompression, ClosedAndCrashedSegmentsReadTheSameInTheReferenceReaderAndOurs) {
  const std::string name = record::FlagName(GetParam());
  const auto recorder = StartRecorder("mcap_compat_" + name, GetParam());
  ASSERT_TRUE(recorder);
  record::Recorder& r = *recorder;
  WriteWorld(&r);
  r.Flush();
  // As kill -9 leaves it: the bytes on disk now, without a summary or footer.
  const std::string crashed = testing::TempDir() + "crashed_" + name + ".mcap";
  fs::copy_file(r.segments().back(), crashed, fs::copy_options::overwrite_existing);
  r.Close();

  const auto closed = RunScript("mcap_check.mjs", r.segments().back(), "--messages");
  ASSERT_TRUE(closed);
  EXPECT_TRUE((*closed)["error"].is_null()) << closed->dump();
  EXPECT_EQ((*closed)["stream"]["messages"], 610) << (*closed)["stream"]["messages"] << " " << (*closed)["error"];
  EXPECT_EQ((*closed)["stream"]["done"], true);
  EXPECT_EQ((*closed)["indexed"]["messages"], 610) << (*closed)["indexed"].dump().substr(0, 300);
  EXPECT_EQ((*closed)["indexed"]["channels"], 3);
  EXPECT_EQ((*closed)["indexed"]["compressions"], nlohmann::json::array({record::ToString(GetParam())}));
  const auto names = (*closed)["stream"]["schema_names"];
  EXPECT_NE(std::find(names.begin(), names.end(), "foxglove.PoseInFrame"), names.end());
  const nlohmann::json ours = OurList(r.segments().back(), true);
  ASSERT_EQ(ours.size(), 610u);
  EXPECT_TRUE((*closed)["stream"]["list"] == ours) << "the stream reader's messages differ from ours";
  EXPECT_TRUE((*closed)["indexed"]["list"] == ours) << "the indexed reader's messages differ from ours";

  const auto died = RunScript("mcap_check.mjs", crashed, "--messages");
  ASSERT_TRUE(died);
  EXPECT_TRUE((*died)["error"].is_null()) << (*died)["error"];
  EXPECT_EQ((*died)["stream"]["messages"], 610);
  EXPECT_EQ((*died)["stream"]["topics"]["birdseye/world"], 300);
  EXPECT_TRUE((*died)["stream"]["list"] == OurList(crashed, false)) << "the crashed segment reads differently";

  // The same messages whatever the compression: each file against the uncompressed one's.
  static std::optional<nlohmann::json> uncompressed;
  if (GetParam() == record::Compression::kNone) uncompressed = ours;
  if (uncompressed) {
    EXPECT_TRUE(ours == *uncompressed) << name << " reads back other messages than none";
  }
}

INSTANTIATE_TEST_SUITE_P(All, McapCompatCompression,
                         testing::Values(record::Compression::kNone, record::Compression::kLz4, record::Compression::kZstd),
                         [](const auto& info) { return record::FlagName(info.param); });

// A message as protobufjs' toObject({longs: String, enums: String, defaults: true, arrays: true})
// shows it, built with C++ protobuf's reflection from the bytes birdseye wrote: every field by its
// .proto name, 64-bit integers as decimal strings, enums by name, unset sub-messages null.
nlohmann::json ToObject(const google::protobuf::Message& m);

nlohmann::json FieldValue(const google::protobuf::Message& m, const google::protobuf::FieldDescriptor* f, int k) {
  using F = google::protobuf::FieldDescriptor;
  const auto* r = m.GetReflection();
  const bool rep = f->is_repeated();
  switch (f->cpp_type()) {
    case F::CPPTYPE_INT32: return rep ? r->GetRepeatedInt32(m, f, k) : r->GetInt32(m, f);
    case F::CPPTYPE_UINT32: return rep ? r->GetRepeatedUInt32(m, f, k) : r->GetUInt32(m, f);
    case F::CPPTYPE_INT64: return std::to_string(rep ? r->GetRepeatedInt64(m, f, k) : r->GetInt64(m, f));
    case F::CPPTYPE_UINT64: return std::to_string(rep ? r->GetRepeatedUInt64(m, f, k) : r->GetUInt64(m, f));
    case F::CPPTYPE_DOUBLE: return rep ? r->GetRepeatedDouble(m, f, k) : r->GetDouble(m, f);
    case F::CPPTYPE_FLOAT: return static_cast<double>(rep ? r->GetRepeatedFloat(m, f, k) : r->GetFloat(m, f));
    case F::CPPTYPE_BOOL: return rep ? r->GetRepeatedBool(m, f, k) : r->GetBool(m, f);
    case F::CPPTYPE_STRING: return rep ? r->GetRepeatedString(m, f, k) : r->GetString(m, f);
    case F::CPPTYPE_ENUM: return (rep ? r->GetRepeatedEnum(m, f, k) : r->GetEnum(m, f))->name();
    case F::CPPTYPE_MESSAGE:
      if (rep) return ToObject(r->GetRepeatedMessage(m, f, k));
      return r->HasField(m, f) ? ToObject(r->GetMessage(m, f)) : nlohmann::json();
  }
  return nullptr;
}

nlohmann::json ToObject(const google::protobuf::Message& m) {
  nlohmann::json o = nlohmann::json::object();
  const auto* d = m.GetDescriptor();
  for (int i = 0; i < d->field_count(); ++i) {
    const auto* f = d->field(i);
    if (!f->is_repeated()) {
      o[f->name()] = FieldValue(m, f, 0);
      continue;
    }
    nlohmann::json a = nlohmann::json::array();
    for (int k = 0; k < m.GetReflection()->FieldSize(m, f); ++k) a.push_back(FieldValue(m, f, k));
    o[f->name()] = a;
  }
  return o;
}

// What was written, decoded by the generated C++ classes (the reference for the JS side).
nlohmann::json Expected(const std::string& full_name, const std::string& bytes) {
  const auto* d = google::protobuf::DescriptorPool::generated_pool()->FindMessageTypeByName(full_name);
  if (!d) {
    ADD_FAILURE() << full_name << " is not a generated type";
    return nullptr;
  }
  std::unique_ptr<google::protobuf::Message> m(google::protobuf::MessageFactory::generated_factory()->GetPrototype(d)->New());
  EXPECT_TRUE(m->ParseFromString(bytes)) << full_name;
  return ToObject(*m);
}

struct Written {
  std::string topic, schema;
  int64_t t_ns;
  std::string bytes;
};

TEST_F(McapCompat, EveryMessageTypeDecodesThroughItsEmbeddedSchemaAsWritten) {
  if (!fs::exists("tests/js/node_modules/protobufjs")) GTEST_SKIP() << "protobufjs is not installed (quickstart.sh test installs it into tests/js)";
  const auto recorder = StartRecorder("mcap_decode");
  ASSERT_TRUE(recorder);
  record::Recorder& r = *recorder;
  std::vector<Written> written;
  std::map<std::string, int> channels;
  auto write = [&](const std::string& topic, wire::SchemaId type, int64_t t_ns, const std::string& bytes) {
    if (!channels.count(topic)) channels[topic] = AddWireChannel(&r, topic, type);
    r.Write(channels[topic], t_ns, t_ns, bytes);
    written.push_back({topic, wire::SchemaFor(type).name, t_ns, bytes});
  };

  constexpr int64_t kT0 = 1'700'000'000'123'456'789;
  field::FieldLayout layout;
  layout.width = 4;
  layout.length = 3;
  layout.floor_tags.push_back({0, 0.2, 1.0, 2.0, M_PI / 2});
  layout.robots = {{"r1", 100, 0.1, 0.12, 0, 0.10}};
  for (int i = 0; i < 3; ++i) {
    const int64_t t = kT0 + i * 33'333'333;
    messages::ZoneFrame f;
    f.node_id = "zone1";
    f.seq = 10 + i;
    f.t_capture_ns = t - 9'000'000;
    f.t_sent_ns = t - 1'000'000;
    f.image_width = 1280;
    f.image_height = 720;
    messages::Detection d;
    d.tag = 100;
    d.robot = "r1";
    for (int k = 0; k < 4; ++k) d.corners_px[k] = Eigen::Vector2d(100.25 + k, 200.5 - k);
    d.decision_margin = 87.25f;
    d.hamming = 1;
    d.x = 1.0 / 3 + i;  // not a short decimal: the doubles must come through bit for bit
    d.y = -0.5;
    d.yaw = 3.1;
    d.cov_xy << 1e-8, 2e-9, 5e-9, 3e-8;
    d.yaw_var = 4e-6;
    d.tag_height = 0.12;
    f.detections = {d};
    f.known_tags = {0, 3};
    f.detect_ms = 12.5;
    f.map_ms = 0.25;
    write(wire::kTopicFrame, wire::SchemaId::kZoneFrame, t, wire::Encode(f));

    messages::NodeStatus s;
    s.node_id = "zone1";
    s.t_sent_ns = t;
    s.fps = 29.9;
    s.frames = 1000 + i;
    s.dropped_frames = 3;
    s.cpu_temperature_c = 61.5;
    s.load_1m = 0.42;
    s.camera_state = messages::CameraState::kOk;
    s.calibration_id = "abc";
    s.clock_offset_ns = -1234567;
    write(wire::kTopicStatus, wire::SchemaId::kNodeStatus, t, wire::Encode(s));

    messages::Track tr;
    tr.robot = "r1";
    tr.tag = 100;
    tr.x = 1.5 + 0.1 * i;
    tr.y = 1.0;
    tr.yaw = 0.3;
    tr.vx = 0.9;
    tr.cov_xy << 1e-6, 0, 0, 2e-6;
    tr.state = messages::TrackState::kConfirmed;
    tr.last_seen_ns = t - 9'000'000;
    tr.zones = {"zone1"};
    messages::WorldState w;
    w.t_ns = t;
    w.seq = i;
    w.tracks = {tr};
    w.zones = {{"zone1", false, 29.9, t - 9'000'000, -1234567, "abc", 1000u + i, 12.5, 0.4, i % 2 == 1, 3.5, 4.25, 1.5, ""}};
    write(wire::kTopicWorld, wire::SchemaId::kWorldState, t, wire::Encode(w));
    write("/robots/r1/pose", wire::SchemaId::kPoseInFrame, t, wire::EncodePoseInFrame(tr, t));
    write("/tf", wire::SchemaId::kFrameTransform, t, wire::EncodeFrameTransform(tr, t));
    write("/map", wire::SchemaId::kSceneUpdate, t, wire::EncodeSceneUpdate(layout, w));
    write(wire::kTopicEvent, wire::SchemaId::kEvent, t,
          wire::Encode(messages::Event{t, messages::kAllEventKinds[i], "r1", "detail " + std::to_string(i), "parking", 2.5}));
    messages::Belief b;
    b.robot = "r1";
    b.t_ns = t;
    b.t_received_ns = t + 1000;
    b.has_pose = true;
    b.x = 1.4;
    b.y = 1.1;
    b.yaw = 0.25;
    b.objects = {{"ball", 2.0, 0.5}};
    write(wire::kTopicBelief, wire::SchemaId::kBelief, t, wire::Encode(b));
    write(wire::kTopicPing, wire::SchemaId::kPing, t, wire::Encode(wire::Ping{"zone1", static_cast<uint64_t>(i), t, t + 10, t + 20}));
  }
  r.Close();
  EXPECT_EQ(channels.size(), wire::kAllSchemaIds.size());

  const auto got = RunScript("mcap_decode.mjs", r.segments().back());
  ASSERT_TRUE(got);
  ASSERT_TRUE((*got)["error"].is_null()) << (*got)["error"];
  const auto& messages = (*got)["messages"];
  ASSERT_EQ(messages.size(), written.size());
  for (size_t i = 0; i < written.size(); ++i) {
    const auto& m = messages[i];
    const auto& w = written[i];
    EXPECT_EQ(m["topic"], w.topic) << i;
    EXPECT_EQ(m["schema"], w.schema) << i;
    EXPECT_EQ(m["log_time"], std::to_string(w.t_ns)) << i;
    EXPECT_EQ(m["message"], Expected(w.schema, w.bytes)) << i << " " << w.schema << "\n got " << m["message"].dump() << "\n want " << Expected(w.schema, w.bytes).dump();
  }
  // And the decoded values mean what was meant (not only what the C++ side also reads).
  EXPECT_EQ(messages[0]["message"]["detections"][0]["x"], 1.0 / 3);
  EXPECT_EQ(messages[0]["message"]["t_capture_ns"], std::to_string(kT0 - 9'000'000));
  EXPECT_EQ(messages[2]["message"]["tracks"][0]["state"], "TRACK_STATE_CONFIRMED");
  EXPECT_EQ(messages[3]["message"]["timestamp"]["seconds"], "1700000000");
  EXPECT_EQ(messages[3]["message"]["timestamp"]["nanos"], 123456789);
  EXPECT_NEAR(messages[3]["message"]["pose"]["orientation"]["z"].get<double>(), std::sin(0.15), 1e-15);
  EXPECT_EQ(messages[6]["message"]["kind"], "zone_stale");
  EXPECT_EQ(messages[9 + 6]["message"]["kind"], "zone_back");
}

}  // namespace
}  // namespace birdseye
