#include "core/record/mcap.h"

#include <lz4frame.h>
#include <zstd.h>

#include <fcntl.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>

#include "core/util/config_error.h"

namespace birdseye::record {

namespace {

// CRC-32 (ISO-HDLC: reflected polynomial 0xEDB88320, as zlib's crc32), what MCAP's CRC fields hold.
constexpr std::array<uint32_t, 256> kCrcTable = [] {
  std::array<uint32_t, 256> t{};
  for (uint32_t i = 0; i < 256; ++i) {
    uint32_t c = i;
    for (int k = 0; k < 8; ++k) c = (c & 1) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
    t[i] = c;
  }
  return t;
}();
uint32_t Crc32(const char* data, size_t size) {
  uint32_t c = 0xFFFFFFFFu;
  for (size_t i = 0; i < size; ++i) c = kCrcTable[(c ^ static_cast<uint8_t>(data[i])) & 0xff] ^ (c >> 8);
  return c ^ 0xFFFFFFFFu;
}

// A chunk claiming more than this uncompressed is damaged: ours hold about chunk_bytes (1 MiB),
// and a corrupt size field must not make the reader allocate gigabytes.
constexpr uint64_t kMaxChunkBytes = uint64_t{256} << 20;

}  // namespace

std::string ToString(Compression compression) {
  switch (compression) {
    case Compression::kZstd: return "zstd";
    case Compression::kLz4: return "lz4";
    case Compression::kNone: break;
  }
  return "";
}

std::string FlagName(Compression compression) {
  return compression == Compression::kNone ? "none" : ToString(compression);
}

std::optional<Compression> ParseCompression(const std::string& name) {
  if (name == "zstd") return Compression::kZstd;
  if (name == "lz4") return Compression::kLz4;
  if (name == "none") return Compression::kNone;
  return std::nullopt;
}

std::string CompressChunk(Compression compression, const std::string& bytes, int zstd_level) {
  std::string out;
  switch (compression) {
    case Compression::kNone:
      return bytes;
    case Compression::kZstd: {
      out.resize(ZSTD_compressBound(bytes.size()));
      const size_t n = ZSTD_compress(out.data(), out.size(), bytes.data(), bytes.size(), zstd_level);
      if (ZSTD_isError(n)) return {};
      out.resize(n);
      return out;
    }
    case Compression::kLz4: {
      // The frame says its content size; no block checksums (the chunk CRC covers the records,
      // and some readers mis-parse them).
      LZ4F_preferences_t prefs{};
      prefs.frameInfo.contentSize = bytes.size();
      out.resize(LZ4F_compressFrameBound(bytes.size(), &prefs));
      const size_t n = LZ4F_compressFrame(out.data(), out.size(), bytes.data(), bytes.size(), &prefs);
      if (LZ4F_isError(n)) return {};
      out.resize(n);
      return out;
    }
  }
  return {};
}

std::optional<std::string> DecompressChunk(const std::string& name, const char* data, size_t size,
                                           uint64_t uncompressed_size, std::string* why) {
  auto fail = [&](const std::string& what) -> std::optional<std::string> {
    if (why) *why = what;
    return std::nullopt;
  };
  if (name.empty()) {
    if (size != uncompressed_size) {
      return fail("uncompressed chunk of " + std::to_string(size) + " bytes says " + std::to_string(uncompressed_size));
    }
    return std::string(data, size);
  }
  if (name != "zstd" && name != "lz4") return fail("unknown compression '" + name + "'");
  if (uncompressed_size > kMaxChunkBytes) {
    return fail(name + " chunk claims " + std::to_string(uncompressed_size) + " bytes uncompressed (more than 256 MiB)");
  }
  std::string out(uncompressed_size, '\0');
  if (name == "zstd") {
    const size_t n = ZSTD_decompress(out.data(), out.size(), data, size);
    if (ZSTD_isError(n)) return fail(std::string("zstd: ") + ZSTD_getErrorName(n));
    if (n != uncompressed_size) {
      return fail("zstd: " + std::to_string(n) + " bytes decoded, the chunk says " + std::to_string(uncompressed_size));
    }
    return out;
  }
  LZ4F_dctx* dctx = nullptr;
  if (LZ4F_isError(LZ4F_createDecompressionContext(&dctx, LZ4F_VERSION))) return fail("lz4: no decompression context");
  size_t in_at = 0, out_at = 0;
  std::string error;
  // One frame: LZ4F_decompress returns 0 when it is complete, a hint > 0 while it needs more input.
  for (;;) {
    size_t in_n = size - in_at, out_n = out.size() - out_at;
    const size_t hint = LZ4F_decompress(dctx, out.data() + out_at, &out_n, data + in_at, &in_n, nullptr);
    if (LZ4F_isError(hint)) {
      error = std::string("lz4: ") + LZ4F_getErrorName(hint);
      break;
    }
    in_at += in_n;
    out_at += out_n;
    if (hint == 0) break;
    if (in_n == 0 && out_n == 0) {
      error = in_at == size ? "lz4: the frame ends early" : "lz4: decodes to more than the chunk says";
      break;
    }
  }
  LZ4F_freeDecompressionContext(dctx);
  if (!error.empty()) return fail(error);
  if (out_at != uncompressed_size) {
    return fail("lz4: " + std::to_string(out_at) + " bytes decoded, the chunk says " + std::to_string(uncompressed_size));
  }
  return out;
}

bool McapWriterOptions::Check(std::string* why) const {
  if (!(chunk_seconds > 0)) {
    if (why) *why = "mcap chunk_seconds: expected > 0 s, got " + util::FormatNumber(chunk_seconds);
    return false;
  }
  if (chunk_bytes == 0) {
    if (why) *why = "mcap chunk_bytes: expected > 0";
    return false;
  }
  if (zstd_level < 1 || zstd_level > 19) {
    if (why) *why = "mcap zstd_level: expected 1..19, got " + std::to_string(zstd_level);
    return false;
  }
  return true;
}
namespace {

constexpr char kMagic[8] = {'\x89', 'M', 'C', 'A', 'P', '0', '\r', '\n'};
enum Op : uint8_t {
  kHeader = 0x01, kFooter = 0x02, kSchema = 0x03, kChannel = 0x04, kMessage = 0x05, kChunk = 0x06,
  kMessageIndex = 0x07, kChunkIndex = 0x08, kStatistics = 0x0B, kDataEnd = 0x0F,
};

void U8(std::string* b, uint8_t v) { b->push_back(static_cast<char>(v)); }
template <typename T>
void Le(std::string* b, T v) {
  for (size_t i = 0; i < sizeof(T); ++i) b->push_back(static_cast<char>((static_cast<uint64_t>(v) >> (8 * i)) & 0xff));
}
void Str(std::string* b, const std::string& s) {
  Le<uint32_t>(b, static_cast<uint32_t>(s.size()));
  b->append(s);
}
std::string Record(uint8_t op, const std::string& body) {
  std::string r;
  U8(&r, op);
  Le<uint64_t>(&r, body.size());
  r.append(body);
  return r;
}

}  // namespace

McapWriter::McapWriter(const McapWriterOptions& options) : options_(options) {}
McapWriter::~McapWriter() { Close(); }

bool McapWriter::Open(const std::string& path, std::string* why) {
  Close();
  fd_ = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd_ < 0) {
    if (why) *why = path + ": cannot create the file: " + std::strerror(errno);
    return false;
  }
  path_ = path;
  offset_ = complete_offset_ = 0;
  failed_ = false;
  error_.clear();
  schemas_.clear();
  channels_.clear();
  chunk_indexes_.clear();
  chunk_records_.clear();
  chunk_index_entries_.clear();
  chunk_empty_ = true;
  message_count_ = 0;
  first_time_ = UINT64_MAX;
  last_time_ = 0;
  channel_counts_.clear();
  sequence_.clear();
  std::string h;
  Str(&h, options_.profile);
  Str(&h, options_.library);
  if (!WriteRaw(std::string(kMagic, 8) + Record(kHeader, h))) {
    if (why) *why = error_;
    return false;
  }
  return true;
}

void McapWriter::Fail(const std::string& what, int error_number) {
  if (failed_) return;
  failed_ = true;
  error_ = path_ + ": " + what + ": " + std::strerror(error_number);
}

bool McapWriter::WriteRaw(const std::string& bytes) {
  if (fd_ < 0 || failed_) return false;
  size_t done = 0;
  while (done < bytes.size()) {
    const long n = options_.write_fn ? options_.write_fn(fd_, bytes.data() + done, bytes.size() - done)
                                     : ::write(fd_, bytes.data() + done, bytes.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      // write(2) returns 0 only for a zero-byte request; treat it as a full disk all the same.
      Fail("write", n < 0 ? errno : ENOSPC);
      return false;
    }
    done += static_cast<size_t>(n);
  }
  offset_ += bytes.size();
  complete_offset_ = offset_;
  return true;
}

namespace {
std::string SchemaBody(uint16_t id, const std::string& name, const std::string& encoding, const std::string& data) {
  std::string b;
  Le<uint16_t>(&b, id);
  Str(&b, name);
  Str(&b, encoding);
  Str(&b, data);
  return b;
}
std::string ChannelBody(uint16_t id, uint16_t schema_id, const std::string& topic, const std::string& encoding,
                        const std::map<std::string, std::string>& metadata) {
  std::string b;
  Le<uint16_t>(&b, id);
  Le<uint16_t>(&b, schema_id);
  Str(&b, topic);
  Str(&b, encoding);
  std::string m;
  for (const auto& [k, v] : metadata) {
    Str(&m, k);
    Str(&m, v);
  }
  Le<uint32_t>(&b, static_cast<uint32_t>(m.size()));
  b.append(m);
  return b;
}
}  // namespace

uint16_t McapWriter::AddSchema(const std::string& name, const std::string& encoding, const std::string& data) {
  const uint16_t id = static_cast<uint16_t>(schemas_.size() + 1);
  schemas_.push_back({id, name, encoding, data});
  CloseChunk();
  WriteRaw(Record(kSchema, SchemaBody(id, name, encoding, data)));
  return id;
}

uint16_t McapWriter::AddChannel(uint16_t schema_id, const std::string& topic, const std::string& message_encoding,
                                const std::map<std::string, std::string>& metadata) {
  const uint16_t id = static_cast<uint16_t>(channels_.size() + 1);
  channels_.push_back({id, schema_id, topic, message_encoding, metadata});
  CloseChunk();
  WriteRaw(Record(kChannel, ChannelBody(id, schema_id, topic, message_encoding, metadata)));
  return id;
}

bool McapWriter::Write(uint16_t channel_id, uint64_t log_time, uint64_t publish_time, const std::string& data) {
  if (fd_ < 0 || failed_) return false;
  if (chunk_empty_) {
    chunk_start_ = chunk_end_ = log_time;
  }
  std::string b;
  Le<uint16_t>(&b, channel_id);
  Le<uint32_t>(&b, sequence_[channel_id]++);
  Le<uint64_t>(&b, log_time);
  Le<uint64_t>(&b, publish_time);
  b.append(data);
  chunk_index_entries_[channel_id].emplace_back(log_time, chunk_records_.size());
  chunk_records_.append(Record(kMessage, b));
  chunk_empty_ = false;
  chunk_start_ = std::min(chunk_start_, log_time);
  chunk_end_ = std::max(chunk_end_, log_time);
  ++message_count_;
  ++channel_counts_[channel_id];
  first_time_ = std::min(first_time_, log_time);
  last_time_ = std::max(last_time_, log_time);
  if (chunk_records_.size() >= options_.chunk_bytes ||
      static_cast<double>(chunk_end_ - chunk_start_) >= options_.chunk_seconds * 1e9) {
    Flush();
  }
  return true;
}

void McapWriter::CloseChunk() {
  if (fd_ < 0 || failed_ || chunk_empty_) return;
  Compression compression = options_.compression;
  std::string records = CompressChunk(compression, chunk_records_, options_.zstd_level);
  if (records.empty()) {  // the compressor failed (out of memory): keep the data, uncompressed
    compression = Compression::kNone;
    records = chunk_records_;
  }
  std::string body;
  Le<uint64_t>(&body, chunk_start_);
  Le<uint64_t>(&body, chunk_end_);
  Le<uint64_t>(&body, chunk_records_.size());
  Le<uint32_t>(&body, Crc32(chunk_records_.data(), chunk_records_.size()));  // of the uncompressed records
  Str(&body, ToString(compression));
  Le<uint64_t>(&body, records.size());
  body.append(records);
  ChunkIndex index;
  index.compression = compression;
  index.start_time = chunk_start_;
  index.end_time = chunk_end_;
  index.offset = offset_;
  const std::string chunk = Record(kChunk, body);
  index.length = chunk.size();
  index.compressed_size = records.size();
  index.uncompressed_size = chunk_records_.size();
  // A chunk that did not reach the file stays open: TakeUnwritten hands its messages back.
  if (!WriteRaw(chunk)) return;
  const uint64_t indexes_start = offset_;
  for (const auto& [channel, entries] : chunk_index_entries_) {
    std::string m;
    Le<uint16_t>(&m, channel);
    Le<uint32_t>(&m, static_cast<uint32_t>(entries.size() * 16));
    for (const auto& [t, o] : entries) {
      Le<uint64_t>(&m, t);
      Le<uint64_t>(&m, o);
    }
    index.message_index_offsets[channel] = offset_;
    WriteRaw(Record(kMessageIndex, m));
  }
  index.message_index_length = offset_ - indexes_start;
  chunk_indexes_.push_back(index);
  chunk_records_.clear();
  chunk_index_entries_.clear();
  chunk_empty_ = true;
}

bool McapWriter::Flush() {
  CloseChunk();
  return fd_ >= 0 && !failed_;
}

std::vector<McapMessage> McapWriter::TakeUnwritten() {
  std::vector<McapMessage> out;
  // The open chunk's records are ours: op, length, then channel, sequence, log and publish time.
  size_t at = 0;
  while (chunk_records_.size() - at >= 9 + 22) {
    uint64_t len = 0;
    for (int k = 0; k < 8; ++k) len |= static_cast<uint64_t>(static_cast<uint8_t>(chunk_records_[at + 1 + k])) << (8 * k);
    const char* b = chunk_records_.data() + at + 9;
    auto le = [b](size_t from, size_t n) {
      uint64_t x = 0;
      for (size_t k = 0; k < n; ++k) x |= static_cast<uint64_t>(static_cast<uint8_t>(b[from + k])) << (8 * k);
      return x;
    };
    McapMessage m;
    m.channel_id = static_cast<uint16_t>(le(0, 2));
    m.sequence = static_cast<uint32_t>(le(2, 4));
    m.log_time_ns = le(6, 8);
    m.publish_time_ns = le(14, 8);
    m.data.assign(b + 22, len - 22);
    out.push_back(std::move(m));
    at += 9 + len;
  }
  message_count_ -= std::min<uint64_t>(message_count_, out.size());
  chunk_records_.clear();
  chunk_index_entries_.clear();
  chunk_empty_ = true;
  return out;
}

bool McapWriter::Close() {
  if (fd_ < 0) return true;
  CloseChunk();
  std::string data_end;
  Le<uint32_t>(&data_end, 0);  // data section CRC not computed
  WriteRaw(Record(kDataEnd, data_end));
  const uint64_t summary_start = offset_;
  for (const auto& s : schemas_) WriteRaw(Record(kSchema, SchemaBody(s.id, s.name, s.encoding, s.data)));
  for (const auto& c : channels_) WriteRaw(Record(kChannel, ChannelBody(c.id, c.schema_id, c.topic, c.encoding, c.metadata)));
  std::string st;
  Le<uint64_t>(&st, message_count_);
  Le<uint16_t>(&st, static_cast<uint16_t>(schemas_.size()));
  Le<uint32_t>(&st, static_cast<uint32_t>(channels_.size()));
  Le<uint32_t>(&st, 0);  // attachments
  Le<uint32_t>(&st, 0);  // metadata
  Le<uint32_t>(&st, static_cast<uint32_t>(chunk_indexes_.size()));
  Le<uint64_t>(&st, message_count_ ? first_time_ : 0);
  Le<uint64_t>(&st, message_count_ ? last_time_ : 0);
  Le<uint32_t>(&st, static_cast<uint32_t>(channel_counts_.size() * 10));
  for (const auto& [c, n] : channel_counts_) {
    Le<uint16_t>(&st, c);
    Le<uint64_t>(&st, n);
  }
  WriteRaw(Record(kStatistics, st));
  for (const auto& ci : chunk_indexes_) {
    std::string b;
    Le<uint64_t>(&b, ci.start_time);
    Le<uint64_t>(&b, ci.end_time);
    Le<uint64_t>(&b, ci.offset);
    Le<uint64_t>(&b, ci.length);
    Le<uint32_t>(&b, static_cast<uint32_t>(ci.message_index_offsets.size() * 10));
    for (const auto& [c, o] : ci.message_index_offsets) {
      Le<uint16_t>(&b, c);
      Le<uint64_t>(&b, o);
    }
    Le<uint64_t>(&b, ci.message_index_length);
    Str(&b, ToString(ci.compression));
    Le<uint64_t>(&b, ci.compressed_size);
    Le<uint64_t>(&b, ci.uncompressed_size);
    WriteRaw(Record(kChunkIndex, b));
  }
  std::string footer;
  Le<uint64_t>(&footer, summary_start);
  Le<uint64_t>(&footer, 0);  // no summary offset section
  Le<uint32_t>(&footer, 0);  // summary CRC not computed
  WriteRaw(Record(kFooter, footer) + std::string(kMagic, 8));
  if (!failed_ && ::fsync(fd_) != 0 && errno != EINVAL) Fail("fsync", errno);
  if (failed_) {
    // Whatever was cut short goes: the file ends on a record boundary and reads up to there.
    if (::ftruncate(fd_, static_cast<off_t>(complete_offset_)) != 0) {
      // Nothing more to do: the reader stops at the truncated record all the same.
    }
  }
  if (::close(fd_) != 0) Fail("close", errno);
  fd_ = -1;
  return !failed_;
}

namespace {

// Bounds-checked little-endian reader over a byte range.
class Cursor {
 public:
  Cursor(const char* p, size_t n) : p_(p), n_(n) {}
  template <typename T>
  bool Get(T* v) {
    if (n_ - i_ < sizeof(T) || i_ > n_) return false;
    uint64_t x = 0;
    for (size_t k = 0; k < sizeof(T); ++k) x |= static_cast<uint64_t>(static_cast<uint8_t>(p_[i_ + k])) << (8 * k);
    *v = static_cast<T>(x);
    i_ += sizeof(T);
    return true;
  }
  bool Bytes(size_t len, std::string* s) {
    if (n_ - i_ < len) return false;
    s->assign(p_ + i_, len);
    i_ += len;
    return true;
  }
  bool Str(std::string* s) {
    uint32_t len;
    return Get(&len) && Bytes(len, s);
  }
  size_t left() const { return n_ - i_; }
  size_t pos() const { return i_; }
  const char* here() const { return p_ + i_; }
  void Skip(size_t n) { i_ += n; }

 private:
  const char* p_;
  size_t n_;
  size_t i_ = 0;
};

bool ReadRecords(Cursor* c, McapContents* out, bool keep, bool top_level, uint64_t base);

bool HandleRecord(uint8_t op, Cursor body, McapContents* out, bool keep, bool top_level, uint64_t at) {
  auto fail = [&](const std::string& what) {
    out->error = "record at byte " + std::to_string(at) + ": " + what;
    return false;
  };
  switch (op) {
    case kSchema: {
      McapSchemaInfo s;
      if (!body.Get(&s.id) || !body.Str(&s.name) || !body.Str(&s.encoding) || !body.Str(&s.data)) return fail("malformed schema");
      out->schemas[s.id] = s;
      return true;
    }
    case kChannel: {
      McapChannelInfo ch;
      if (!body.Get(&ch.id) || !body.Get(&ch.schema_id) || !body.Str(&ch.topic) || !body.Str(&ch.message_encoding)) {
        return fail("malformed channel");
      }
      out->channels[ch.id] = ch;
      return true;
    }
    case kMessage: {
      McapMessage m;
      if (!body.Get(&m.channel_id) || !body.Get(&m.sequence) || !body.Get(&m.log_time_ns) || !body.Get(&m.publish_time_ns)) {
        return fail("malformed message");
      }
      if (keep) body.Bytes(body.left(), &m.data);
      out->messages.push_back(std::move(m));
      return true;
    }
    case kChunk: {
      // The specification puts chunks at the top level only; one inside a chunk would otherwise
      // nest (a recursion as deep, and a copy as large, as the file lets it be).
      if (!top_level) return fail("chunk inside a chunk");
      uint64_t start, end, size, len;
      uint32_t crc;
      std::string compression;
      if (!body.Get(&start) || !body.Get(&end) || !body.Get(&size) || !body.Get(&crc) || !body.Str(&compression) ||
          !body.Get(&len) || body.left() < len) {
        return fail("malformed chunk");
      }
      // A damaged chunk costs only its own messages: its length is known, so skip it whole
      // (nothing of it is kept) and go on with the next record.
      auto damaged = [&](const std::string& what) {
        if (out->damaged_chunks++ == 0) out->damage = "chunk at byte " + std::to_string(at) + ": " + what;
        return true;
      };
      std::string decode_error;
      const auto records = DecompressChunk(compression, body.here(), len, size, &decode_error);
      if (!records) return damaged(decode_error + "; skipped");
      if (crc != 0 && Crc32(records->data(), records->size()) != crc) return damaged("CRC mismatch; skipped");
      const size_t kept = out->messages.size();
      Cursor inner(records->data(), records->size());
      if (!ReadRecords(&inner, out, keep, false, at)) {
        out->messages.resize(kept);  // none of a damaged chunk's messages
        const std::string what = out->error;
        out->error.clear();
        return damaged(what + "; skipped");
      }
      return true;
    }
    default:
      return true;  // indexes, statistics, attachments, metadata: not needed for a linear read
  }
}

bool ReadRecords(Cursor* c, McapContents* out, bool keep, bool top_level, uint64_t base) {
  while (c->left() > 0) {
    const uint64_t at = base + c->pos();
    uint8_t op;
    uint64_t len;
    if (!c->Get(&op) || !c->Get(&len) || c->left() < len) {
      out->error = "truncated record at byte " + std::to_string(at);
      return false;
    }
    Cursor body(c->here(), len);
    c->Skip(len);
    if (top_level && op == kFooter) {
      if (c->left() == 8 && std::memcmp(c->here(), kMagic, 8) == 0) {
        out->complete = true;
        return true;
      }
      out->error = "footer without trailing magic";
      return false;
    }
    if (!HandleRecord(op, body, out, keep, top_level, at)) return false;
  }
  if (top_level) out->error = "file ends without a footer (the writer did not close it)";
  return top_level ? false : true;
}

}  // namespace

McapContents ReadMcap(const std::string& path, bool keep_messages) {
  McapContents out;
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    out.error = path + ": cannot open";
    return out;
  }
  std::stringstream ss;
  ss << in.rdbuf();
  out = ParseMcap(ss.str(), keep_messages);
  if (!out.error.empty()) out.error = path + ": " + out.error;
  return out;
}

McapContents ParseMcap(const std::string& bytes, bool keep_messages) {
  McapContents out;
  if (bytes.size() < 8 || std::memcmp(bytes.data(), kMagic, 8) != 0) {
    out.error = "not an MCAP file (bad magic)";
    return out;
  }
  Cursor c(bytes.data() + 8, bytes.size() - 8);
  ReadRecords(&c, &out, keep_messages, true, 8);
  return out;
}

}  // namespace birdseye::record
