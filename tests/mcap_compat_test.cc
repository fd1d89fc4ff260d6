// birdseye's MCAP files read by the reference reader, @mcap/core (tests/js, installed by
// `quickstart.sh test`): a closed segment by both its stream and indexed readers, and a segment
// whose writer died (flushed chunks, no summary) by its stream reader.
#include <cstdio>
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "core/record/recorder.h"
#include "core/wire/foxglove.h"
#include "core/wire/schemas.h"
#include "core/wire/wire.h"

namespace birdseye {
namespace {

namespace fs = std::filesystem;

std::optional<nlohmann::json> CheckWithMcapCore(const std::string& path) {
  FILE* p = popen(("node tests/js/mcap_check.mjs '" + path + "' 2>&1").c_str(), "r");
  if (!p) return std::nullopt;
  std::string out;
  char buf[4096];
  size_t n;
  while ((n = fread(buf, 1, sizeof(buf), p)) > 0) out.append(buf, n);
  pclose(p);
  try {
    return nlohmann::json::parse(out);
  } catch (const std::exception&) {
    ADD_FAILURE() << "mcap_check printed: " << out;
    return std::nullopt;
  }
}

class McapCompat : public testing::Test {
 protected:
  void SetUp() override {
    if (!fs::exists("tests/js/node_modules/@mcap/core")) {
      GTEST_SKIP() << "@mcap/core is not installed (quickstart.sh test installs it into tests/js)";
    }
  }
};

int AddWireChannel(record::Recorder* r, const std::string& topic, wire::SchemaId type) {
  const auto s = wire::SchemaFor(type);
  return r->AddChannel(topic, s.name, s.encoding, s.data);
}

TEST_F(McapCompat, ClosedAndCrashedSegmentsAreReadableByTheReferenceReader) {
  const std::string dir = testing::TempDir() + "mcap_compat";
  fs::remove_all(dir);
  record::RecorderOptions o;
  o.dir = dir;
  o.segment_seconds = 100;
  record::Recorder r(o);
  std::string why;
  ASSERT_TRUE(r.Start(&why)) << why;
  const int world = AddWireChannel(&r, wire::kTopicWorld, wire::SchemaId::kWorldState);
  const int pose = AddWireChannel(&r, "/robots/r1/pose", wire::SchemaId::kPoseInFrame);
  const int scene = AddWireChannel(&r, "/map", wire::SchemaId::kSceneUpdate);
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
    r.Write(world, ns, ns, wire::Encode(w));
    r.Write(pose, ns, ns, wire::EncodePoseInFrame(t, ns));
    if (i % 30 == 0) r.Write(scene, ns, ns, wire::EncodeSceneUpdate(layout, w));
  }
  r.Flush();
  // As kill -9 leaves it: the bytes on disk now, without a summary or footer.
  const std::string crashed = testing::TempDir() + "crashed.mcap";
  fs::copy_file(r.segments().back(), crashed, fs::copy_options::overwrite_existing);
  r.Close();

  const auto closed = CheckWithMcapCore(r.segments().back());
  ASSERT_TRUE(closed);
  EXPECT_TRUE((*closed)["error"].is_null()) << closed->dump();
  EXPECT_EQ((*closed)["stream"]["messages"], 610) << closed->dump();
  EXPECT_EQ((*closed)["stream"]["done"], true);
  EXPECT_EQ((*closed)["indexed"]["messages"], 610) << closed->dump();
  EXPECT_EQ((*closed)["indexed"]["channels"], 3);
  const auto names = (*closed)["stream"]["schema_names"];
  EXPECT_NE(std::find(names.begin(), names.end(), "foxglove.PoseInFrame"), names.end());

  const auto died = CheckWithMcapCore(crashed);
  ASSERT_TRUE(died);
  EXPECT_TRUE((*died)["error"].is_null()) << died->dump();
  EXPECT_EQ((*died)["stream"]["messages"], 610) << died->dump();
  EXPECT_EQ((*died)["stream"]["topics"]["birdseye/world"], 300);
}

}  // namespace
}  // namespace birdseye
