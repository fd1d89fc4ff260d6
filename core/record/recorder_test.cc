#include "core/record/recorder.h"

#include <filesystem>
#include <set>

#include <gtest/gtest.h>

#include "core/record/log_reader.h"
#include "core/record/mcap.h"

namespace birdseye::record {
namespace {

namespace fs = std::filesystem;

std::string FreshDir(const std::string& name) {
  const fs::path dir = fs::path(testing::TempDir()) / name;
  fs::remove_all(dir);
  return dir.string();
}

TEST(Recorder, TwoRecordersOnOneFolderInTheSameSecondKeepBothRecordings) {
  // Two aggregators started together on one folder (or a restart within a second) get the same
  // timestamped name; the second must not truncate the first's file.
  const std::string dir = FreshDir("recorder_same_second");
  RecorderOptions o;
  o.dir = dir;
  Recorder a(o), b(o);
  std::string why;
  ASSERT_TRUE(a.Start(&why)) << why;
  ASSERT_TRUE(b.Start(&why)) << why;
  const int ca = a.AddChannel("t", "s", "protobuf", "schema-a");
  const int cb = b.AddChannel("t", "s", "protobuf", "schema-b");
  for (int i = 0; i < 5; ++i) a.Write(ca, 1'000'000'000 + i, 1'000'000'000 + i, "a");
  for (int i = 0; i < 3; ++i) b.Write(cb, 2'000'000'000 + i, 2'000'000'000 + i, "b");
  a.Close();
  b.Close();
  ASSERT_EQ(a.segments().size(), 1u);
  ASSERT_EQ(b.segments().size(), 1u);
  EXPECT_NE(a.segments()[0], b.segments()[0]);
  std::multiset<std::string> payloads;
  for (const auto& m : ReadTopics(Segments(dir), {"t"})) payloads.insert(m.data);
  EXPECT_EQ(payloads.count("a"), 5u);
  EXPECT_EQ(payloads.count("b"), 3u);
}

TEST(Recorder, RollsSegmentsEachCompleteWithAllChannels) {
  RecorderOptions o;
  o.dir = FreshDir("segments_test");
  o.segment_seconds = 1.0;
  Recorder r(o);
  std::string why;
  ASSERT_TRUE(r.Start(&why)) << why;
  const int a = r.AddChannel("/a", "s.A", "protobuf", "A");
  const int b = r.AddChannel("/b", "s.B", "protobuf", "B");
  for (int64_t i = 0; i < 350; ++i) r.Write(i % 2 ? a : b, 5'000'000'000 + i * 10'000'000, 0, "m");
  r.Close();
  ASSERT_EQ(r.segments().size(), 4u);  // 3.5 s of log time
  size_t total = 0;
  for (const auto& s : r.segments()) {
    const auto c = ReadMcap(s);
    EXPECT_TRUE(c.complete) << c.error;
    EXPECT_EQ(c.channels.size(), 2u);
    total += c.messages.size();
  }
  EXPECT_EQ(total, 350u);
}

TEST(RecorderOptions, OutOfRangeFieldsAreNamed) {
  RecorderOptions o;
  std::string why;
  EXPECT_FALSE(o.Check(&why));  // no folder
  EXPECT_NE(why.find("recording folder"), std::string::npos) << why;
  o.dir = "x";
  EXPECT_TRUE(o.Check(&why)) << why;
  o.segment_seconds = 0;
  EXPECT_FALSE(o.Check(&why));
  EXPECT_EQ(why, "--segment-seconds: expected > 0 s, got 0");
  o.segment_seconds = 60;
  o.mcap.chunk_seconds = -1;
  EXPECT_FALSE(o.Check(&why));
  EXPECT_EQ(why, "mcap chunk_seconds: expected > 0 s, got -1");
}

}  // namespace
}  // namespace birdseye::record
