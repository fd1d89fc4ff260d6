#include "core/record/mcap.h"

#include <fstream>

#include <gtest/gtest.h>

namespace birdseye::record {
namespace {

std::string Temp(const std::string& name) { return testing::TempDir() + name; }

// 300 messages 10 ms apart (payload: 50 times the letter 'a' + i % 26) in 0.1 s chunks, on a
// writer opened at path; the caller closes or flushes it.
void WriteLetters(McapWriter* w, const std::string& path) {
  std::string why;
  ASSERT_TRUE(w->Open(path, &why)) << why;
  const uint16_t ch = w->AddChannel(w->AddSchema("s", "protobuf", "x"), "/t", "protobuf");
  for (int i = 0; i < 300; ++i) w->Write(ch, i * 10'000'000ull, 0, std::string(50, 'a' + i % 26));
}

McapWriterOptions TenthSecondChunks() {
  McapWriterOptions o;
  o.chunk_seconds = 0.1;
  return o;
}

std::string ReadBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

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
    McapWriter w(TenthSecondChunks());
    WriteLetters(&w, path);
    w.Flush();  // as a killed writer leaves it: no summary, no footer
    const std::string bytes = ReadBytes(path);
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

TEST(Mcap, ADamagedChunkCostsOnlyItsOwnMessages) {
  // One flipped byte inside a chunk's records (a bad sector, a torn write): the chunk's CRC no
  // longer matches; the chunks before and after it are still read, in order.
  const std::string path = Temp("damaged.mcap");
  {
    McapWriter w(TenthSecondChunks());
    WriteLetters(&w, path);
    w.Close();
  }
  std::string bytes = ReadBytes(path);
  const auto whole = ReadMcap(path);
  ASSERT_TRUE(whole.complete);
  ASSERT_EQ(whole.messages.size(), 300u);
  // A payload byte of a message in the middle of the file (a run of 50 equal letters).
  const size_t at = bytes.find(std::string(50, 'u'), bytes.size() / 2);
  ASSERT_NE(at, std::string::npos);
  bytes[at + 10] ^= 0x01;
  const std::string broken = Temp("damaged_copy.mcap");
  std::ofstream(broken, std::ios::binary).write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  const auto c = ReadMcap(broken);
  EXPECT_TRUE(c.complete) << c.error;
  EXPECT_EQ(c.damaged_chunks, 1u);
  EXPECT_NE(c.damage.find("CRC mismatch"), std::string::npos) << c.damage;
  // 0.1 s chunks of 10 ms messages: exactly one run of consecutive messages (one chunk, about 10)
  // is missing, and it holds a message with the damaged letter; everything else is there in order.
  std::vector<int> missing;
  size_t k = 0;
  for (int i = 0; i < 300; ++i) {
    if (k < c.messages.size() && c.messages[k].log_time_ns == i * 10'000'000ull) {
      ++k;
    } else {
      missing.push_back(i);
    }
  }
  EXPECT_EQ(k, c.messages.size());  // nothing out of order or invented
  ASSERT_GE(missing.size(), 5u);
  ASSERT_LE(missing.size(), 15u);
  EXPECT_EQ(missing.back() - missing.front() + 1, static_cast<int>(missing.size()));
  bool holds_u = false;
  for (int i : missing) holds_u = holds_u || i % 26 == 'u' - 'a';
  EXPECT_TRUE(holds_u);
  EXPECT_EQ(c.messages.back().log_time_ns, 299 * 10'000'000ull);
}

}  // namespace
}  // namespace birdseye::record
