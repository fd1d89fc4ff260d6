#pragma once
// Rolling MCAP segments: everything goes to DIR/PREFIX_<start>_<NNNN>.mcap (<start> the UTC wall
// time the segment was opened, YYYYMMDD-hhmmss.mmm; NNNN its index in this process; "_1", "_2" ...
// appended when that name is taken, so an existing file is never overwritten); a new segment starts
// every `segment_seconds` of log time, each a complete MCAP file with every schema and channel,
// so a segment stands on its own. Only the segment being written can lack its summary after a
// crash, and it is still readable chunk by chunk.
#include <memory>
#include <string>
#include <vector>

#include "core/record/mcap.h"

namespace birdseye::record {

struct RecorderOptions {
  std::string dir;                 // created when missing
  std::string prefix = "birdseye";
  double segment_seconds = 60;     // log time per segment, s
  McapWriterOptions mcap;
  // False with *why naming the field (dir, --segment-seconds, the chunk options) when out of range.
  bool Check(std::string* why = nullptr) const;
};

// Not thread-safe.
class Recorder {
 public:
  explicit Recorder(const RecorderOptions& options);
  ~Recorder();
  // Creates the folder and the first segment; false with *why on failure.
  bool Start(std::string* why);
  // Declares a channel; returns its handle for Write. Channels may be added at any time.
  int AddChannel(const std::string& topic, const std::string& schema_name, const std::string& schema_encoding,
                 const std::string& schema_data, const std::string& message_encoding = "protobuf");
  void Write(int channel, int64_t log_time_ns, int64_t publish_time_ns, const std::string& data);
  void Flush();
  void Close();
  const std::vector<std::string>& segments() const { return segments_; }
  uint64_t messages() const { return messages_; }

 private:
  bool OpenSegment(int64_t start_ns, std::string* why);
  struct ChannelSpec {
    std::string topic, schema_name, schema_encoding, schema_data, message_encoding;
    uint16_t id = 0;  // in the current segment
  };
  RecorderOptions options_;
  std::unique_ptr<McapWriter> writer_;
  std::vector<ChannelSpec> channels_;
  std::vector<std::string> segments_;
  int64_t segment_start_ns_ = 0;
  bool segment_has_time_ = false;
  uint64_t messages_ = 0;
  int index_ = 0;
};

}  // namespace birdseye::record
