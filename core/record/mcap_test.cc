#include "core/record/mcap.h"

#include <unistd.h>

#include <cerrno>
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

McapWriterOptions TenthSecondChunks(Compression compression = Compression::kNone) {
  McapWriterOptions o;
  o.chunk_seconds = 0.1;
  o.compression = compression;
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

TEST(Mcap, AWriteFailureCutsTheFileAtItsLastWholeRecordAndHandsBackTheRest) {
  // A disk with room for 5000 bytes: the chunk that crosses it is written short, then ENOSPC.
  auto free_bytes = std::make_shared<long>(5000);
  McapWriterOptions o = TenthSecondChunks();
  o.write_fn = [free_bytes](int fd, const char* data, size_t size) -> long {
    if (*free_bytes <= 0) {
      errno = ENOSPC;
      return -1;
    }
    const long n = ::write(fd, data, std::min<size_t>(size, static_cast<size_t>(*free_bytes)));
    *free_bytes -= n;
    return n;
  };
  const std::string path = Temp("mcap_enospc.mcap");
  McapWriter w(o);
  WriteLetters(&w, path);
  ASSERT_TRUE(w.failed());
  EXPECT_NE(w.error().find("No space left on device"), std::string::npos) << w.error();
  EXPECT_FALSE(w.Write(1, 5'000'000'000ull, 0, "refused"));
  const std::vector<McapMessage> unwritten = w.TakeUnwritten();
  EXPECT_FALSE(w.Close());
  const auto c = ReadMcap(path);
  EXPECT_FALSE(c.complete);
  EXPECT_EQ(c.damaged_chunks, 0u);
  EXPECT_NE(c.error.find("ends without a footer"), std::string::npos) << c.error;
  EXPECT_LE(ReadBytes(path).size(), 5000u);
  // What is in the file and what was handed back: the first messages, each once, in order.
  ASSERT_GT(c.messages.size(), 0u);
  ASSERT_EQ(unwritten.size(), 11u);  // one chunk: log times spanning 0.1 s, ends included
  for (size_t i = 0; i < c.messages.size(); ++i) EXPECT_EQ(c.messages[i].log_time_ns, i * 10'000'000ull);
  for (size_t i = 0; i < unwritten.size(); ++i) {
    const size_t k = c.messages.size() + i;
    EXPECT_EQ(unwritten[i].log_time_ns, k * 10'000'000ull);
    EXPECT_EQ(unwritten[i].data, std::string(50, static_cast<char>('a' + k % 26)));
    EXPECT_EQ(unwritten[i].channel_id, 1);
  }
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
    McapWriter w(TenthSecondChunks(Compression::kNone));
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

// One top-level chunk record as found by walking the file: where it starts and its fields.
struct ChunkAt {
  size_t offset;               // of the opcode byte
  std::string compression;     // the chunk's `compression` field
  uint64_t uncompressed_size;  // its `uncompressed_size` field
  size_t records_offset, records_size;  // the (compressed) records inside the file
};
uint64_t LeAt(const std::string& b, size_t at, int n) {
  uint64_t v = 0;
  for (int k = 0; k < n; ++k) v |= static_cast<uint64_t>(static_cast<uint8_t>(b[at + k])) << (8 * k);
  return v;
}
// Walks the records after the magic (opcode u8, length u64) as the specification frames them.
std::vector<ChunkAt> Chunks(const std::string& b) {
  std::vector<ChunkAt> out;
  for (size_t at = 8; at + 9 <= b.size();) {
    const uint8_t op = static_cast<uint8_t>(b[at]);
    const uint64_t len = LeAt(b, at + 1, 8);
    if (op == 0x06) {
      const size_t body = at + 9;
      ChunkAt c;
      c.offset = at;
      c.uncompressed_size = LeAt(b, body + 16, 8);
      const uint64_t name_len = LeAt(b, body + 28, 4);
      c.compression = b.substr(body + 32, name_len);
      c.records_size = LeAt(b, body + 32 + name_len, 8);
      c.records_offset = body + 32 + name_len + 8;
      out.push_back(c);
    }
    if (op == 0x02) break;  // footer
    at += 9 + len;
  }
  return out;
}

class McapCompression : public testing::TestWithParam<Compression> {};

TEST_P(McapCompression, ChunksSayTheirCompressionAndReadBackExactly) {
  const std::string path = Temp("compressed_" + ToString(GetParam()) + ".mcap");
  {
    McapWriter w(TenthSecondChunks(GetParam()));
    WriteLetters(&w, path);
    w.Close();
  }
  const std::string bytes = ReadBytes(path);
  const auto chunks = Chunks(bytes);
  // 3 s of 10 ms messages; a chunk closes when it spans 0.1 s: 11 messages each, 3 in the last.
  ASSERT_EQ(chunks.size(), 28u);
  const std::string expected_name = GetParam() == Compression::kZstd ? "zstd" : GetParam() == Compression::kLz4 ? "lz4" : "";
  uint64_t uncompressed = 0, stored = 0;
  for (const auto& c : chunks) {
    EXPECT_EQ(c.compression, expected_name);
    if (GetParam() == Compression::kNone) {
      EXPECT_EQ(c.records_size, c.uncompressed_size);
    }
    uncompressed += c.uncompressed_size;
    stored += c.records_size;
  }
  // Each message record: opcode 1 + length 8 + channel 2 + sequence 4 + two times 8 + 50 letters.
  EXPECT_EQ(uncompressed, 300u * 81u);
  if (GetParam() != Compression::kNone) {
    EXPECT_LT(stored, uncompressed / 2);  // runs of one letter
  }
  const auto read = ReadMcap(path);
  EXPECT_TRUE(read.complete) << read.error;
  EXPECT_EQ(read.damaged_chunks, 0u) << read.damage;
  ASSERT_EQ(read.messages.size(), 300u);
  for (int i = 0; i < 300; ++i) {
    EXPECT_EQ(read.messages[i].log_time_ns, i * 10'000'000ull);
    EXPECT_EQ(read.messages[i].data, std::string(50, 'a' + i % 26));
  }
}

TEST_P(McapCompression, AFlippedByteInOneChunkCostsOnlyThatChunk) {
  const std::string path = Temp("flipped_" + ToString(GetParam()) + ".mcap");
  {
    McapWriter w(TenthSecondChunks(GetParam()));
    WriteLetters(&w, path);
    w.Close();
  }
  std::string bytes = ReadBytes(path);
  const auto chunks = Chunks(bytes);
  ASSERT_EQ(chunks.size(), 28u);
  // Chunk 12 holds messages 132..142; flip a byte in the middle of its (compressed) records.
  const auto& c = chunks[12];
  bytes[c.records_offset + c.records_size / 2] ^= 0x40;
  const std::string broken = Temp("flipped_copy.mcap");
  std::ofstream(broken, std::ios::binary).write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  const auto read = ReadMcap(broken);
  EXPECT_TRUE(read.complete) << read.error;
  EXPECT_EQ(read.damaged_chunks, 1u);
  EXPECT_NE(read.damage.find("skipped"), std::string::npos) << read.damage;
  ASSERT_EQ(read.messages.size(), 289u);
  for (size_t k = 0; k < read.messages.size(); ++k) {
    const uint64_t i = k < 132 ? k : k + 11;
    EXPECT_EQ(read.messages[k].log_time_ns, i * 10'000'000ull);
    EXPECT_EQ(read.messages[k].data, std::string(50, static_cast<char>('a' + i % 26)));
  }
}

INSTANTIATE_TEST_SUITE_P(All, McapCompression, testing::Values(Compression::kNone, Compression::kLz4, Compression::kZstd),
                         [](const auto& info) { return info.param == Compression::kNone ? std::string("none") : ToString(info.param); });

TEST(Mcap, AnUnknownCompressionIsADamagedChunkNotAStop) {
  const std::string path = Temp("unknown_compression.mcap");
  {
    McapWriter w(TenthSecondChunks(Compression::kZstd));
    WriteLetters(&w, path);
    w.Close();
  }
  std::string bytes = ReadBytes(path);
  const auto chunks = Chunks(bytes);
  ASSERT_EQ(chunks.size(), 28u);
  bytes.replace(chunks[3].records_offset - 8 - 4, 4, "zstx");  // the name just before compressed_size
  const std::string renamed = Temp("unknown_compression_copy.mcap");
  std::ofstream(renamed, std::ios::binary).write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  const auto read = ReadMcap(renamed);
  EXPECT_TRUE(read.complete) << read.error;
  EXPECT_EQ(read.damaged_chunks, 1u);
  EXPECT_NE(read.damage.find("unknown compression 'zstx'"), std::string::npos) << read.damage;
  EXPECT_EQ(read.messages.size(), 289u);
}

// Raw MCAP records for inputs no writer makes.
std::string LeBytes(uint64_t v, int n) {
  std::string b;
  for (int k = 0; k < n; ++k) b.push_back(static_cast<char>((v >> (8 * k)) & 0xff));
  return b;
}
std::string RawRecord(uint8_t op, const std::string& body) { return std::string(1, static_cast<char>(op)) + LeBytes(body.size(), 8) + body; }
// The head of an uncompressed chunk (op 0x06, CRC 0: not checked) whose records, records_size
// bytes, follow it.
constexpr size_t kRawChunkHead = 49;
std::string RawChunkHead(size_t records_size) {
  return std::string(1, '\x06') + LeBytes(40 + records_size, 8) + LeBytes(0, 8) + LeBytes(0, 8) + LeBytes(records_size, 8) +
         LeBytes(0, 4) + LeBytes(0, 4) + LeBytes(records_size, 8);
}
const std::string kRawMagic("\x89MCAP0\r\n", 8);

// Found by tests/fuzz (fuzz_mcap): chunks nested in chunks were read recursively, a stack frame
// and a copy of the rest per level, so a 1 MB file of 20 000 nested chunks overflowed the stack.
// A chunk inside a chunk is malformed: the outer chunk is skipped as damaged, the rest read.
TEST(Mcap, AChunkInsideAChunkIsADamagedChunkNotARecursion) {
  const std::string message = RawRecord(0x05, LeBytes(1, 2) + LeBytes(0, 4) + LeBytes(5, 8) + LeBytes(5, 8) + "payload");
  const size_t levels = 20000;
  std::string file = kRawMagic;
  for (size_t level = levels; level > 0; --level) file += RawChunkHead(message.size() + (level - 1) * kRawChunkHead);
  file += message + RawChunkHead(message.size()) + message + RawRecord(0x02, std::string(20, '\0')) + kRawMagic;
  const auto read = ParseMcap(file);
  EXPECT_TRUE(read.complete) << read.error;
  EXPECT_EQ(read.damaged_chunks, 1u);
  EXPECT_NE(read.damage.find("chunk inside a chunk"), std::string::npos) << read.damage;
  ASSERT_EQ(read.messages.size(), 1u);  // the second, top-level chunk's
  EXPECT_EQ(read.messages[0].data, "payload");
}

TEST(Mcap, ParseMcapReadsBytesAsReadMcapReadsTheFile) {
  const std::string path = Temp("parse_bytes.mcap");
  {
    McapWriter w(TenthSecondChunks(Compression::kLz4));
    WriteLetters(&w, path);
    w.Close();
  }
  const auto from_file = ReadMcap(path), from_bytes = ParseMcap(ReadBytes(path));
  EXPECT_TRUE(from_bytes.complete) << from_bytes.error;
  ASSERT_EQ(from_bytes.messages.size(), from_file.messages.size());
  EXPECT_EQ(from_bytes.messages.back().data, from_file.messages.back().data);
  EXPECT_EQ(ParseMcap("not mcap").error, "not an MCAP file (bad magic)");
}

TEST(Compression, NamesAreTheSpecificationsAndTheFlags) {
  EXPECT_EQ(ToString(Compression::kZstd), "zstd");
  EXPECT_EQ(ToString(Compression::kLz4), "lz4");
  EXPECT_EQ(ToString(Compression::kNone), "");
  EXPECT_EQ(FlagName(Compression::kNone), "none");
  EXPECT_EQ(FlagName(Compression::kLz4), "lz4");
  EXPECT_EQ(ParseCompression("zstd"), Compression::kZstd);
  EXPECT_EQ(ParseCompression("lz4"), Compression::kLz4);
  EXPECT_EQ(ParseCompression("none"), Compression::kNone);
  EXPECT_EQ(ParseCompression(""), std::nullopt);
  EXPECT_EQ(ParseCompression("gzip"), std::nullopt);
  EXPECT_EQ(McapWriterOptions().compression, Compression::kZstd);  // the default
}

TEST(Compression, DecompressRejectsAWrongSizeAndGarbage) {
  std::string payload;
  for (int i = 0; i < 5000; ++i) payload += static_cast<char>((i * 7919) % 251);
  for (const auto c : {Compression::kLz4, Compression::kZstd}) {
    const std::string packed = CompressChunk(c, payload);
    ASSERT_FALSE(packed.empty());
    std::string why;
    const auto back = DecompressChunk(ToString(c), packed.data(), packed.size(), payload.size(), &why);
    ASSERT_TRUE(back) << why;
    EXPECT_EQ(*back, payload);
    EXPECT_FALSE(DecompressChunk(ToString(c), packed.data(), packed.size(), payload.size() + 1, &why));
    EXPECT_FALSE(DecompressChunk(ToString(c), packed.data(), packed.size() / 2, payload.size(), &why));
    EXPECT_FALSE(DecompressChunk(ToString(c), payload.data(), payload.size(), payload.size(), &why));
    EXPECT_FALSE(DecompressChunk(ToString(c), packed.data(), packed.size(), uint64_t{1} << 40, &why));
    EXPECT_NE(why.find("256 MiB"), std::string::npos) << why;
  }
}

}  // namespace
}  // namespace birdseye::record
