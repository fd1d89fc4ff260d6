#pragma once
// MCAP files, written from the public specification (mcap.dev/spec), version 0: chunked,
// chunks compressed with zstd (default), lz4 (the LZ4 frame format) or not at all, with message
// indexes, a summary (schemas, channels, statistics, chunk indexes)
// and a footer. Chunks are closed and handed to the OS at least every `chunk_seconds` of log
// time, so a process killed with SIGKILL leaves a file whose every closed chunk is readable by
// a streaming reader: at most one chunk (default 0.25 s) is lost.
//
// Write errors (a full disk: ENOSPC; EIO; a short write) are detected on every write(2), and at
// Close on fsync(2) and close(2). After the first one the writer takes nothing more: the file
// is cut back to the end of its last complete record (so what was written stays readable by
// ReadMcap, without a footer) and TakeUnwritten hands back the messages that are not in it.
#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace birdseye::record {

// How chunk records are compressed; the chunk's `compression` field is ToString's ("" for none).
enum class Compression { kNone, kLz4, kZstd };
// "zstd", "lz4" or "" (kNone), exactly as the MCAP specification spells them in a chunk.
std::string ToString(Compression compression);
// The --compression flag's values: "zstd", "lz4", "none".
std::optional<Compression> ParseCompression(const std::string& name);
// The --compression flag's value for compression: "zstd", "lz4" or "none".
std::string FlagName(Compression compression);
// Compresses bytes as the MCAP chunk `compression` says (a whole zstd frame with its content size,
// or one LZ4 frame; zstd_level 1..19); kNone returns them unchanged. "" when the compressor
// fails. Never throws.
std::string CompressChunk(Compression compression, const std::string& bytes, int zstd_level = 3);
// Reverses CompressChunk for a chunk whose `compression` field is name ("", "zstd", "lz4") and
// whose records are uncompressed_size bytes; nullopt with *why when the name is unknown, the
// data does not decode or it decodes to another size.
std::optional<std::string> DecompressChunk(const std::string& name, const char* data, size_t size,
                                           uint64_t uncompressed_size, std::string* why);

struct McapWriterOptions {
  double chunk_seconds = 0.25;          // close a chunk when its log-time span reaches this, s
  size_t chunk_bytes = 1 << 20;         // or when it holds this many bytes
  std::string profile;                  // header profile ("" : none)
  std::string library = "birdseye";
  Compression compression = Compression::kZstd;  // chunk compression (--compression)
  int zstd_level = 3;                   // zstd level when compression is zstd, 1 (fast) .. 19
  // Every write(2) of the file goes through this (fd, bytes, size; returns what write(2) does,
  // errno set on -1). Empty: ::write. Tests inject a full disk here.
  std::function<long(int fd, const char* data, size_t size)> write_fn;
  // False with *why naming the field when chunk_seconds or chunk_bytes is not positive or
  // zstd_level is outside 1..19.
  bool Check(std::string* why = nullptr) const;
};

// One message record: what a streaming read found, or what a writer could not write
// (McapWriter::TakeUnwritten).
struct McapMessage {
  uint16_t channel_id;
  uint32_t sequence;
  uint64_t log_time_ns, publish_time_ns;
  std::string data;
};

// Not thread-safe. Every write goes to the OS at chunk close; nothing throws.
class McapWriter {
 public:
  explicit McapWriter(const McapWriterOptions& options = {});
  ~McapWriter();  // Close()s
  McapWriter(const McapWriter&) = delete;
  McapWriter& operator=(const McapWriter&) = delete;

  // Creates the file and writes magic and header; false with *why on failure.
  bool Open(const std::string& path, std::string* why);
  bool is_open() const { return fd_ >= 0; }
  // True once a write, fsync or close of the file failed; error() says which and why
  // ("PATH: write: No space left on device").
  bool failed() const { return failed_; }
  const std::string& error() const { return error_; }

  // Registers a schema (id > 0) and a channel; written before any message that uses them.
  uint16_t AddSchema(const std::string& name, const std::string& encoding, const std::string& data);
  uint16_t AddChannel(uint16_t schema_id, const std::string& topic, const std::string& message_encoding,
                      const std::map<std::string, std::string>& metadata = {});

  // Buffers one message into the open chunk; closes the chunk when it is full or old. False
  // (the message not taken) when the file is not open or has failed.
  bool Write(uint16_t channel_id, uint64_t log_time_ns, uint64_t publish_time_ns, const std::string& data);
  // Closes the open chunk and writes it to the OS; false when the file has failed.
  bool Flush();
  // Flushes, then writes data end, summary and footer, fsyncs and closes the file. A file that
  // has failed (or fails now) is cut back to the end of its last complete record and closed
  // without a summary. False when anything failed (see error()).
  bool Close();
  // The messages Write accepted that are not in the file (the open chunk, or the chunk whose
  // write failed), in write order; the writer forgets them. Channel ids are this writer's.
  std::vector<McapMessage> TakeUnwritten();

  uint64_t message_count() const { return message_count_; }
  // Bytes handed to the file so far (the open chunk's records not included).
  uint64_t bytes_written() const { return offset_; }
  const std::string& path() const { return path_; }

 private:
  struct ChunkIndex {
    uint64_t start_time, end_time, offset, length, message_index_length;
    std::map<uint16_t, uint64_t> message_index_offsets;
    Compression compression;
    uint64_t compressed_size, uncompressed_size;
  };
  struct Schema {
    uint16_t id;
    std::string name, encoding, data;
  };
  struct Channel {
    uint16_t id, schema_id;
    std::string topic, encoding;
    std::map<std::string, std::string> metadata;
  };
  // Writes one or more whole records; false (and failed_) on the first error.
  bool WriteRaw(const std::string& bytes);
  void Fail(const std::string& what, int error_number);
  void CloseChunk();

  McapWriterOptions options_;
  int fd_ = -1;
  std::string path_;
  uint64_t offset_ = 0;
  uint64_t complete_offset_ = 0;  // end of the last record written whole, B
  bool failed_ = false;
  std::string error_;
  std::vector<Schema> schemas_;
  std::vector<Channel> channels_;
  // Open chunk.
  std::string chunk_records_;
  std::map<uint16_t, std::vector<std::pair<uint64_t, uint64_t>>> chunk_index_entries_;
  uint64_t chunk_start_ = 0, chunk_end_ = 0;
  bool chunk_empty_ = true;
  std::vector<ChunkIndex> chunk_indexes_;
  // Statistics.
  uint64_t message_count_ = 0, first_time_ = UINT64_MAX, last_time_ = 0;
  std::map<uint16_t, uint64_t> channel_counts_;
  std::map<uint16_t, uint32_t> sequence_;
};

// What a streaming read of an MCAP file found.
struct McapChannelInfo {
  uint16_t id, schema_id;
  std::string topic, message_encoding;
};
struct McapSchemaInfo {
  uint16_t id;
  std::string name, encoding, data;
};
struct McapContents {
  std::map<uint16_t, McapSchemaInfo> schemas;
  std::map<uint16_t, McapChannelInfo> channels;
  std::vector<McapMessage> messages;
  bool complete = false;   // footer and trailing magic found
  std::string error;       // where and why reading stopped early ("" when complete)
  size_t damaged_chunks = 0;  // chunks skipped: CRC mismatch, undecodable compressed data, malformed inner record
  std::string damage;         // the first of them: where and why ("" when none)
};

// Reads every record in file order; stops at the first truncated or malformed top-level record
// and says so in `error`, keeping what came before. A chunk whose CRC does not match or whose
// compressed records do not decode (or use an unknown compression) or whose inner records are
// malformed is skipped whole (its framing is intact, so the chunks after it
// are still read) and counted in damaged_chunks. Never throws. messages may be skipped (counted only)
// when keep_messages is false.
McapContents ReadMcap(const std::string& path, bool keep_messages = true);

// As ReadMcap, from a whole file's bytes in memory (error without a path in front).
McapContents ParseMcap(const std::string& bytes, bool keep_messages = true);

}  // namespace birdseye::record
