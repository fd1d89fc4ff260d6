#pragma once
// Rolling MCAP segments: everything goes to DIR/PREFIX_<start>_<NNNN>.mcap (<start> the UTC wall
// time the segment was opened, YYYYMMDD-hhmmss.mmm; NNNN its index in this process; "_1", "_2" ...
// appended when that name is taken, so an existing file is never overwritten); a new segment starts
// every `segment_seconds` of segment_clock time (log time, or the recorder's monotonic clock for a
// live recorder, so that messages stamped far apart never open segments), each a complete MCAP
// file with every schema and channel, so a segment stands on its own. Only the segment being written can lack its summary after a
// crash, and it is still readable chunk by chunk.
//
// Retention (keep, max_bytes): the oldest closed segments of DIR whose names match this prefix's
// segment pattern exactly (IsSegmentName: earlier runs' included) are deleted, each logged at
// info; never the open segment, never another file, never a segment another recorder has open
// (each recorder holds an flock on its open segment). "Oldest" is: earlier runs' segments first,
// in name order, then this run's own closed segments in the order it opened them. With a sane
// clock that is name order; when the wall clock went back (a Pi without a real-time clock
// booting with an old date, detected when a new segment's name sorts before an existing one's,
// warned once) it still deletes what was written first, never this run's newest data.
//
// Write failures (a full disk, an I/O error, the folder gone): the broken segment is closed as
// well as it can be (cut back to its last complete record; the messages in it stay readable),
// an outage begins (one warning), and opening a new segment is retried with back-off
// (retry_initial_s doubling to retry_max_s; a failed attempt leaves no file). Messages during
// the outage, and those the broken segment could not take, wait in memory up to buffer_bytes
// and are written in order when a segment opens again (one line when the outage ends); the ones
// that did not fit are dropped and counted.
#include <cstdint>
#include <deque>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "core/record/mcap.h"
#include "core/util/clock.h"

namespace birdseye::record {

// What segment_seconds counts.
enum class SegmentClock {
  kLogTime,    // the messages' log times: a replay writing recorded times gets the segments of the original
  kMonotonic,  // the recorder's injected monotonic clock: a live recorder, whatever the messages' stamps
};

struct RecorderOptions {
  std::string dir;                 // created when missing
  std::string prefix = "birdseye";
  double segment_seconds = 60;     // time per segment (segment_clock), s
  SegmentClock segment_clock = SegmentClock::kLogTime;  // the aggregator's live recorder: kMonotonic
  int keep = 0;                    // --keep: at most this many segments, the open one included (0: all)
  uint64_t max_bytes = 0;          // --max-bytes: closed segments + the open one, bytes (0: no limit)
  McapWriterOptions mcap;          // chunking and --compression (and the tests' write hook)
  uint64_t buffer_bytes = uint64_t{64} << 20;  // --record-buffer: messages held during a write outage, B (64 MiB)
  double retry_initial_s = 1;      // first wait before reopening after a write failure, s
  double retry_max_s = 30;         // the wait doubles up to this, s
  // False with *why naming the field (dir, prefix, --segment-seconds, --keep, the chunk options)
  // when out of range.
  bool Check(std::string* why = nullptr) const;
};

// True when file_name (no folder) is a segment name a recorder with this prefix writes:
// PREFIX_YYYYMMDD-hhmmss.mmm_NNNN.mcap, NNNN four or more digits, optionally _N before .mcap.
bool IsSegmentName(const std::string& file_name, const std::string& prefix);

// What the recorder lost and held back since it started.
struct RecorderFaults {
  uint64_t write_errors = 0;      // failed writes, fsyncs, closes and segment opens reported by the OS
  uint64_t dropped_messages = 0;  // messages lost: did not fit the outage buffer, or still in it at Close
  uint64_t outages = 0;           // write outages begun
  double outage_seconds = 0;      // time spent in outages, the current one included, s
  bool in_outage = false;         // not recording now: messages go to the buffer
  uint64_t buffered_messages = 0; // messages waiting in the buffer now
  uint64_t buffered_bytes = 0;    // their payload bytes
};

// Not thread-safe.
class Recorder {
 public:
  // wall_ns (ns since the epoch) names the segments; tests inject a fixed one. mono_ns (any
  // monotonic clock, ns) times the reopening back-off and the outages, and the segments with
  // SegmentClock::kMonotonic.
  explicit Recorder(const RecorderOptions& options, std::function<int64_t()> wall_ns = util::WallNs,
                    std::function<int64_t()> mono_ns = util::MonotonicNs);
  ~Recorder();
  // Creates the folder and the first segment. False with *why only for a configuration error:
  // the folder cannot be created (permissions, a read-only mount, a file in the way), is not a
  // folder, or this process cannot write in it. A disk that is full or failing (ENOSPC, EDQUOT,
  // EIO) is not one: the earlier segments past keep/max_bytes are deleted, and if the first
  // segment still cannot be written the recorder starts in a write outage (one warning, messages
  // buffered, reopening retried with back-off as after a failure while recording) and true.
  bool Start(std::string* why);
  // Declares a channel; returns its handle for Write. Channels may be added at any time.
  int AddChannel(const std::string& topic, const std::string& schema_name, const std::string& schema_encoding,
                 const std::string& schema_data, const std::string& message_encoding = "protobuf");
  // Writes a message; during a write outage buffers it (and retries opening when due). Never
  // throws, never blocks beyond a write(2).
  void Write(int channel, int64_t log_time_ns, int64_t publish_time_ns, const std::string& data);
  // Writes the open chunk out; during an outage, retries opening when due.
  void Flush();
  // Closes the open segment; buffered messages get one last attempt, then count as dropped.
  void Close();
  // Every segment this recorder opened, in order (retention may have deleted the oldest).
  const std::vector<std::string>& segments() const { return segments_; }
  // Messages in the segments (accepted by a segment's writer and not handed back by a failure).
  uint64_t messages() const { return messages_; }
  // Write errors, drops and outages so far (outage_seconds as of now on mono_ns).
  RecorderFaults faults() const;
  // Segments retention deleted so far (this run's and earlier runs').
  uint64_t deleted_segments() const { return deleted_segments_; }

 private:
  bool OpenSegment(int64_t start_ns, std::string* why);
  void CloseSegment();
  struct Pending {
    int channel;
    int64_t log_time_ns, publish_time_ns;
    std::string data;
  };
  // Into the open segment (rolling over when due); false when there is no segment or it failed.
  bool WriteNow(int channel, int64_t log_time_ns, int64_t publish_time_ns, const std::string& data);
  // After a write failure: the failed segment's unwritten messages to the buffer's front, the
  // segment closed, the outage begun.
  void Fail();
  // Holds a message for after the outage, or drops it when the buffer is full.
  void Buffer(Pending message, bool front);
  // During an outage: when the back-off has passed, opens a segment and writes the buffer out.
  void Retry();
  // Warns once when a segment of this prefix in the folder sorts after path (the clock went back).
  void WarnIfClockWentBack(const std::string& path);
  // Lists the closed segments of this prefix (oldest first, as the header says), then applies Retain.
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
  std::function<int64_t()> mono_ns_;
  std::deque<Pending> buffer_;  // oldest first
  uint64_t buffer_bytes_ = 0;
  RecorderFaults faults_;
  std::string outage_reason_;
  int64_t outage_start_ns_ = 0, next_retry_ns_ = 0;  // mono_ns
  double retry_wait_s_ = 0;
  uint64_t outage_dropped_ = 0;  // in the current outage
  bool clock_warned_ = false;
};

}  // namespace birdseye::record
