#include "core/record/recorder.h"

#include <filesystem>
#include <fstream>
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

// A wall clock that reads 2026-12-15 05:00:00.250 UTC plus step_ns more at every call.
std::function<int64_t()> SteppingClock(int64_t step_ns) {
  auto t = std::make_shared<int64_t>(1'797'310'800'250'000'000 - step_ns);
  return [t, step_ns] { return *t += step_ns; };
}

// The files of dir (names only), sorted.
std::vector<std::string> Files(const std::string& dir) {
  std::vector<std::string> out;
  for (const auto& e : fs::directory_iterator(dir)) out.push_back(e.path().filename().string());
  std::sort(out.begin(), out.end());
  return out;
}
std::string Name(const std::string& path) { return fs::path(path).filename().string(); }

// 10 ms messages from log time 5 s on, seconds s long, on one channel ("/a"); returns its handle.
void WriteSeconds(Recorder* r, int channel, int first_message, int messages) {
  for (int i = first_message; i < first_message + messages; ++i) {
    r->Write(channel, 5'000'000'000 + int64_t{i} * 10'000'000, 0, std::string(200, static_cast<char>('a' + i % 26)));
  }
}

TEST(Recorder, TwoRecordersOnOneFolderInTheSameMillisecondKeepBothRecordings) {
  // Two aggregators started together on one folder (or a restart within a millisecond) get the
  // same timestamped name; the second must not truncate the first's file. The clock is fixed, so
  // the names do collide.
  const std::string dir = FreshDir("recorder_same_second");
  RecorderOptions o;
  o.dir = dir;
  Recorder a(o, SteppingClock(0)), b(o, SteppingClock(0));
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
  EXPECT_EQ(Name(a.segments()[0]), "birdseye_20261215-050000.250_0000.mcap");
  EXPECT_EQ(Name(b.segments()[0]), "birdseye_20261215-050000.250_0000_1.mcap");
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

TEST(Recorder, ARestartInTheSameMillisecondDoesNotOverwriteThePreviousRun) {
  const std::string dir = FreshDir("recorder_restart");
  RecorderOptions o;
  o.dir = dir;
  std::string why;
  {
    Recorder first(o, SteppingClock(0));
    ASSERT_TRUE(first.Start(&why)) << why;
    const int c = first.AddChannel("t", "s", "protobuf", "x");
    for (int i = 0; i < 4; ++i) first.Write(c, 1'000'000'000 + i, 0, "first");
  }
  Recorder second(o, SteppingClock(0));
  ASSERT_TRUE(second.Start(&why)) << why;
  const int c = second.AddChannel("t", "s", "protobuf", "x");
  second.Write(c, 3'000'000'000, 0, "second");
  second.Close();
  EXPECT_EQ(Files(dir), (std::vector<std::string>{"birdseye_20261215-050000.250_0000.mcap",
                                                  "birdseye_20261215-050000.250_0000_1.mcap"}));
  const auto first = ReadMcap(dir + "/birdseye_20261215-050000.250_0000.mcap");
  EXPECT_TRUE(first.complete) << first.error;
  ASSERT_EQ(first.messages.size(), 4u);
  EXPECT_EQ(first.messages[0].data, "first");
}

TEST(Recorder, KeepThreeLeavesExactlyTheNewestThreeAndForeignFiles) {
  const std::string dir = FreshDir("recorder_keep");
  fs::create_directories(dir);
  // Not ours: other names, another prefix, a near miss of the pattern. Ours: an earlier run's
  // segment, the oldest of all, which retention counts and deletes.
  const std::vector<std::string> foreign = {"notes.txt", "other_20200101-000000.000_0000.mcap",
                                            "birdseye_20200101-000000.000_0000.mcap.bak",
                                            "birdseye_20200101-000000.00_0000.mcap", "birdseyes_20200101-000000.000_0000.mcap",
                                            "birdseye_20200101-000000.000_000.mcap"};
  for (const auto& f : foreign) std::ofstream(dir + "/" + f) << "keep me";
  std::ofstream(dir + "/birdseye_20200101-000000.000_0000.mcap") << "an earlier run";
  RecorderOptions o;
  o.dir = dir;
  o.segment_seconds = 1;
  o.keep = 3;
  o.mcap.chunk_seconds = 0.1;
  Recorder r(o, SteppingClock(1'000'000'000));
  std::string why;
  ASSERT_TRUE(r.Start(&why)) << why;
  const int a = r.AddChannel("/a", "s.A", "protobuf", "A");
  WriteSeconds(&r, a, 0, 1000);  // log times 5.00 .. 14.99 s: ten 1 s segments
  ASSERT_EQ(r.segments().size(), 10u);
  // While the tenth is open: exactly the newest three of ours, the open one among them.
  std::vector<std::string> expected = foreign;
  for (size_t i = 7; i < 10; ++i) expected.push_back(Name(r.segments()[i]));
  std::sort(expected.begin(), expected.end());
  EXPECT_EQ(Files(dir), expected);
  EXPECT_EQ(r.deleted_segments(), 8u);  // the earlier run's and this run's first seven
  for (const auto& f : foreign) {
    std::ifstream in(dir + "/" + f);
    std::string text;
    std::getline(in, text);
    EXPECT_EQ(text, "keep me") << f;
  }
  r.Close();
  // The open segment was never touched: complete, with its second of messages.
  const auto last = ReadMcap(r.segments().back());
  EXPECT_TRUE(last.complete) << last.error;
  ASSERT_EQ(last.messages.size(), 100u);
  EXPECT_EQ(last.messages.front().log_time_ns, 14'000'000'000u);
  EXPECT_EQ(last.messages.back().log_time_ns, 14'990'000'000u);
}

TEST(Recorder, MaxBytesKeepsTheTotalUnderTheLimitPlusOneSegment) {
  const std::string dir = FreshDir("recorder_max_bytes");
  RecorderOptions o;
  o.dir = dir;
  o.segment_seconds = 1;
  o.mcap.chunk_seconds = 0.1;
  o.mcap.compression = Compression::kNone;  // ~23 kB a segment: 100 messages of 200 bytes + framing
  o.max_bytes = 60'000;
  Recorder r(o, SteppingClock(1'000'000'000));
  std::string why;
  ASSERT_TRUE(r.Start(&why)) << why;
  const int a = r.AddChannel("/a", "s.A", "protobuf", "A");
  uint64_t largest_segment = 0, most = 0;
  for (int i = 0; i < 1000; ++i) {
    WriteSeconds(&r, a, i, 1);
    uint64_t total = 0;
    for (const auto& e : fs::directory_iterator(dir)) {
      total += e.file_size();
      largest_segment = std::max<uint64_t>(largest_segment, e.file_size());
    }
    most = std::max(most, total);
  }
  r.Close();
  EXPECT_GT(largest_segment, 20'000u);
  EXPECT_LE(most, o.max_bytes + largest_segment);
  EXPECT_GT(most, o.max_bytes / 2);  // it did record up to about the limit
  // What remains is the newest segments, this run's last among them.
  const auto files = Files(dir);
  ASSERT_GE(files.size(), 2u);
  ASSERT_LE(files.size(), 4u);
  EXPECT_EQ(r.deleted_segments(), 10u - files.size());
  for (size_t i = 0; i < files.size(); ++i) EXPECT_EQ(files[i], Name(r.segments()[10 - files.size() + i]));
}

TEST(Recorder, RetentionLeavesASegmentAnotherRecorderHasOpen) {
  // Two recorders on one folder and prefix (a misconfiguration, but not a data loss): the second's
  // --keep 1 sees the first's open segment as closed, and must leave it.
  const std::string dir = FreshDir("recorder_shared_prefix");
  RecorderOptions o;
  o.dir = dir;
  Recorder a(o, SteppingClock(1'000'000'000));
  std::string why;
  ASSERT_TRUE(a.Start(&why)) << why;
  const int ca = a.AddChannel("t", "s", "protobuf", "x");
  a.Write(ca, 1'000'000'000, 0, "a");
  o.keep = 1;
  Recorder b(o, SteppingClock(1'000'000'000));
  ASSERT_TRUE(b.Start(&why)) << why;
  EXPECT_TRUE(fs::exists(a.segments()[0]));
  EXPECT_EQ(b.deleted_segments(), 0u);
  a.Write(ca, 1'100'000'000, 0, "a");
  a.Close();
  const auto read = ReadMcap(a.segments()[0]);
  EXPECT_TRUE(read.complete) << read.error;
  EXPECT_EQ(read.messages.size(), 2u);
}

TEST(Recorder, SegmentNamesArePrefixStampIndex) {
  EXPECT_TRUE(IsSegmentName("birdseye_20261215-050000.250_0000.mcap", "birdseye"));
  EXPECT_TRUE(IsSegmentName("birdseye_20261215-050000.250_12345.mcap", "birdseye"));
  EXPECT_TRUE(IsSegmentName("birdseye_20261215-050000.250_0000_12.mcap", "birdseye"));
  EXPECT_TRUE(IsSegmentName("zone.1_20261215-050000.250_0000.mcap", "zone.1"));
  EXPECT_FALSE(IsSegmentName("birdseye_20261215-050000.250_0000_.mcap", "birdseye"));
  EXPECT_FALSE(IsSegmentName("birdseye_20261215-050000.250_0000.mcap.tmp", "birdseye"));
  EXPECT_FALSE(IsSegmentName("birdseye_20261215-050000_0000.mcap", "birdseye"));
  EXPECT_FALSE(IsSegmentName("birdseye_2026121a-050000.250_0000.mcap", "birdseye"));
  EXPECT_FALSE(IsSegmentName("birdseye_20261215-050000.250_0000.mcap", "birds"));
  EXPECT_FALSE(IsSegmentName("x_birdseye_20261215-050000.250_0000.mcap", "birdseye"));
  EXPECT_FALSE(IsSegmentName("birdseye_20261215-050000.250_0000.MCAP", "birdseye"));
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
  o.mcap.chunk_seconds = 0.25;
  o.keep = -1;
  EXPECT_FALSE(o.Check(&why));
  EXPECT_EQ(why, "--keep: expected >= 0 segments (0: keep all), got -1");
  o.keep = 3;
  o.prefix = "a/b";
  EXPECT_FALSE(o.Check(&why));
  EXPECT_NE(why.find("prefix"), std::string::npos) << why;
  o.prefix = "birdseye";
  o.mcap.zstd_level = 0;
  EXPECT_FALSE(o.Check(&why));
  EXPECT_EQ(why, "mcap zstd_level: expected 1..19, got 0");
}

}  // namespace
}  // namespace birdseye::record
