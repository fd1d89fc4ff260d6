#include "core/record/mcap.h"

#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "core/record/recorder.h"

namespace birdseye::record {
namespace {

std::string Temp(const std::string& name) { return testing::TempDir() + name; }

TEST(Mcap, WriteThenReadEveryMessageInOrder) {
  const std::string path = Temp("basic.mcap");
  {
    McapWriter w;
    std::string why;
    ASSERT_TRUE(w.Open(path, &why)) << why;
    const uint16_t s = w.AddSchema("test.Msg", "protobuf", std::string("\x01\x02\x00\x03", 4));
    const uint16_t a = w.AddChannel(s, "/a", "protobuf", {{"k", "v"}});
    const uint16_t b = w.AddChannel(s, "/b", "protobuf");
    for (uint64_t i = 0; i < 1000; ++i) w.Write(i % 3 ? a : b, 1'000'000'000ull + i * 10'000'000ull, 0, "payload" + std::to_string(i));
    w.Close();
  }
  const auto c = ReadMcap(path);
  EXPECT_TRUE(c.complete) << c.error;
  EXPECT_EQ(c.error, "");
  ASSERT_EQ(c.messages.size(), 1000u);
  EXPECT_EQ(c.schemas.at(1).data, std::string("\x01\x02\x00\x03", 4));
  EXPECT_EQ(c.channels.at(2).topic, "/b");
  for (uint64_t i = 0; i < 1000; ++i) {
    EXPECT_EQ(c.messages[i].data, "payload" + std::to_string(i));
    EXPECT_EQ(c.messages[i].log_time_ns, 1'000'000'000ull + i * 10'000'000ull);
  }
}

TEST(Mcap, AFileCutAnywhereKeepsEveryClosedChunk) {
  const std::string path = Temp("cut.mcap");
  {
    McapWriterOptions o;
    o.chunk_seconds = 0.1;
    McapWriter w(o);
    std::string why;
    ASSERT_TRUE(w.Open(path, &why));
    const uint16_t ch = w.AddChannel(w.AddSchema("s", "protobuf", "x"), "/t", "protobuf");
    for (int i = 0; i < 300; ++i) w.Write(ch, i * 10'000'000ull, 0, std::string(50, 'a' + i % 26));
    w.Flush();  // as a killed writer leaves it: no summary, no footer
    std::ifstream in(path, std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    for (size_t cut : {bytes.size(), bytes.size() - 7, bytes.size() / 2, size_t(40)}) {
      const std::string p = Temp("cut_part.mcap");
      std::ofstream(p, std::ios::binary).write(bytes.data(), static_cast<std::streamsize>(cut));
      const auto c = ReadMcap(p);
      EXPECT_FALSE(c.complete);
      EXPECT_NE(c.error, "");
      if (cut == bytes.size()) {
        EXPECT_EQ(c.messages.size(), 300u);
      }
      for (size_t i = 0; i < c.messages.size(); ++i) EXPECT_EQ(c.messages[i].log_time_ns, i * 10'000'000ull);
    }
    w.Close();
  }
  EXPECT_TRUE(ReadMcap(path).complete);
}

TEST(Mcap, GarbageIsAnErrorNotACrash) {
  const std::string path = Temp("garbage.mcap");
  std::ofstream(path) << "definitely not mcap";
  const auto c = ReadMcap(path);
  EXPECT_NE(c.error.find("bad magic"), std::string::npos);
  EXPECT_NE(ReadMcap(Temp("missing.mcap")).error.find("cannot open"), std::string::npos);
}

TEST(Recorder, RollsSegmentsEachCompleteWithAllChannels) {
  RecorderOptions o;
  o.dir = Temp("segments_test");
  std::filesystem::remove_all(o.dir);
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

}  // namespace
}  // namespace birdseye::record
