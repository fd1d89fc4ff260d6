#include "core/record/mcap.h"

#include "core/util/config_error.h"
#include <cstring>
#include <fstream>
#include <sstream>

#include <zlib.h>

namespace birdseye::record {

bool McapWriterOptions::Check(std::string* why) const {
  if (!(chunk_seconds > 0)) {
    if (why) *why = "mcap chunk_seconds: expected > 0 s, got " + util::FormatNumber(chunk_seconds);
    return false;
  }
  if (chunk_bytes == 0) {
    if (why) *why = "mcap chunk_bytes: expected > 0";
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
  file_ = std::fopen(path.c_str(), "wb");
  if (!file_) {
    if (why) *why = path + ": cannot create the file: " + std::strerror(errno);
    return false;
  }
  path_ = path;
  offset_ = 0;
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
  WriteRaw(std::string(kMagic, 8));
  std::string h;
  Str(&h, options_.profile);
  Str(&h, options_.library);
  WriteRaw(Record(kHeader, h));
  std::fflush(file_);
  return true;
}

void McapWriter::WriteRaw(const std::string& bytes) {
  if (!file_) return;
  std::fwrite(bytes.data(), 1, bytes.size(), file_);
  offset_ += bytes.size();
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

void McapWriter::Write(uint16_t channel_id, uint64_t log_time, uint64_t publish_time, const std::string& data) {
  if (!file_) return;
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
}

void McapWriter::CloseChunk() {
  if (!file_ || chunk_empty_) return;
  std::string body;
  Le<uint64_t>(&body, chunk_start_);
  Le<uint64_t>(&body, chunk_end_);
  Le<uint64_t>(&body, chunk_records_.size());
  const uint32_t crc = static_cast<uint32_t>(
      crc32(0L, reinterpret_cast<const Bytef*>(chunk_records_.data()), static_cast<uInt>(chunk_records_.size())));
  Le<uint32_t>(&body, crc);
  Str(&body, "");  // no compression
  Le<uint64_t>(&body, chunk_records_.size());
  body.append(chunk_records_);
  ChunkIndex index;
  index.start_time = chunk_start_;
  index.end_time = chunk_end_;
  index.offset = offset_;
  const std::string chunk = Record(kChunk, body);
  index.length = chunk.size();
  index.size = chunk_records_.size();
  WriteRaw(chunk);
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

void McapWriter::Flush() {
  CloseChunk();
  if (file_) std::fflush(file_);
}

void McapWriter::Close() {
  if (!file_) return;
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
    Str(&b, "");
    Le<uint64_t>(&b, ci.size);
    Le<uint64_t>(&b, ci.size);
    WriteRaw(Record(kChunkIndex, b));
  }
  std::string footer;
  Le<uint64_t>(&footer, summary_start);
  Le<uint64_t>(&footer, 0);  // no summary offset section
  Le<uint32_t>(&footer, 0);  // summary CRC not computed
  WriteRaw(Record(kFooter, footer));
  WriteRaw(std::string(kMagic, 8));
  std::fclose(file_);
  file_ = nullptr;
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

bool HandleRecord(uint8_t op, Cursor body, McapContents* out, bool keep, uint64_t at) {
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
      uint64_t start, end, size, len;
      uint32_t crc;
      std::string compression;
      if (!body.Get(&start) || !body.Get(&end) || !body.Get(&size) || !body.Get(&crc) || !body.Str(&compression) ||
          !body.Get(&len) || body.left() < len) {
        return fail("malformed chunk");
      }
      if (!compression.empty()) return fail("compressed chunk ('" + compression + "') is not supported");
      // A damaged chunk costs only its own messages: its length is known, so skip it whole
      // (nothing of it is kept) and go on with the next record.
      auto damaged = [&](const std::string& what) {
        if (out->damaged_chunks++ == 0) out->damage = "chunk at byte " + std::to_string(at) + ": " + what;
        return true;
      };
      if (crc != 0) {
        const uint32_t actual = static_cast<uint32_t>(crc32(0L, reinterpret_cast<const Bytef*>(body.here()), static_cast<uInt>(len)));
        if (actual != crc) return damaged("CRC mismatch; skipped");
      }
      const size_t kept = out->messages.size();
      Cursor inner(body.here(), len);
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
    if (!HandleRecord(op, body, out, keep, at)) return false;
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
  const std::string bytes = ss.str();
  if (bytes.size() < 8 || std::memcmp(bytes.data(), kMagic, 8) != 0) {
    out.error = path + ": not an MCAP file (bad magic)";
    return out;
  }
  Cursor c(bytes.data() + 8, bytes.size() - 8);
  ReadRecords(&c, &out, keep_messages, true, 8);
  if (!out.error.empty()) out.error = path + ": " + out.error;
  return out;
}

}  // namespace birdseye::record
