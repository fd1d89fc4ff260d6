#pragma once
// Rolling MCAP segments: everything goes to DIR/PREFIX_<start>_<NNNN>.mcap (<start> the UTC wall
// time the segment was opened, YYYYMMDD-hhmmss.mmm; NNNN its index in this process; "_1", "_2" ...
// appended when that name is taken, so an existing file is never overwritten); a new segment starts
// every `segment_seconds` of log time, each a complete MCAP file with every schema and channel,
// so a segment stands on its own. Only the segment being written can lack its summary after a
// crash, and it is still readable chunk by chunk.
//
// Retention (keep, max_bytes): the oldest closed segments of DIR whose names match this prefix's
// segment pattern exactly (IsSegmentName: earlier runs' included) are deleted, each logged at
// info; never the open segment, never another file, never a segment another recorder has open
// (each recorder holds an flock on its open segment).
#include <cstdint>
#include <deque>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "core/record/mcap.h"
#include "core/util/clock.h"

namespace birdseye::record {

struct RecorderOptions {
  std::string dir;                 // created when missing
  std::string prefix = "birdseye";
  double segment_seconds = 60;     // log time per segment, s
  int keep = 0;                    // --keep: at most this many segments, the open one included (0: all)
  uint64_t max_bytes = 0;          // --max-bytes: closed segments + the open one, bytes (0: no limit)
  McapWriterOptions mcap;          // chunking and --compression
  // False with *why naming the field (dir, prefix, --segment-seconds, --keep, the chunk options)
  // when out of range.
  bool Check(std::string* why = nullptr) const;
};

// True when file_name (no folder) is a segment name a recorder with this prefix writes:
// PREFIX_YYYYMMDD-hhmmss.mmm_NNNN.mcap, NNNN four or more digits, optionally _N before .mcap.
bool IsSegmentName(const std::string& file_name, const std::string& prefix);

// Not thread-safe.
class Recorder {
 public:
  // wall_ns (ns since the epoch) names the segments; tests inject a fixed one.
  explicit Recorder(const RecorderOptions& options, std::function<int64_t()> wall_ns = util::WallNs);
  ~Recorder();
  // Creates the folder and the first segment; false with *why on failure.
  bool Start(std::string* why);
  // Declares a channel; returns its handle for Write. Channels may be added at any time.
  int AddChannel(const std::string& topic, const std::string& schema_name, const std::string& schema_encoding,
                 const std::string& schema_data, const std::string& message_encoding = "protobuf");
  void Write(int channel, int64_t log_time_ns, int64_t publish_time_ns, const std::string& data);
  void Flush();
  void Close();
  // Every segment this recorder opened, in order (retention may have deleted the oldest).
  const std::vector<std::string>& segments() const { return segments_; }
  uint64_t messages() const { return messages_; }
  // Segments retention deleted so far (this run's and earlier runs').
  uint64_t deleted_segments() const { return deleted_segments_; }

 private:
  bool OpenSegment(int64_t start_ns, std::string* why);
  void CloseSegment();
  // Lists the closed segments of this prefix (oldest first), then applies Retain.
  void ScanClosed();
  // Deletes the oldest closed segments while keep or max_bytes is exceeded.
  void Retain();
  struct ClosedSegment {
    std::string path;
    uint64_t bytes;
  };
  struct ChannelSpec {
    std::string topic, schema_name, schema_encoding, schema_data, message_encoding;
    uint16_t id = 0;  // in the current segment
  };
  RecorderOptions options_;
  std::unique_ptr<McapWriter> writer_;
  std::vector<ChannelSpec> channels_;
  std::vector<std::string> segments_;
  std::function<int64_t()> wall_ns_;
  int lock_fd_ = -1;  // the open segment, flock'ed so that other recorders' retention leaves it
  std::deque<ClosedSegment> closed_;
  uint64_t closed_bytes_ = 0;
  uint64_t deleted_segments_ = 0;
  int64_t segment_start_ns_ = 0;
  bool segment_has_time_ = false;
  uint64_t messages_ = 0;
  int index_ = 0;
};

}  // namespace birdseye::record
