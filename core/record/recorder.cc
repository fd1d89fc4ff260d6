#include "core/record/recorder.h"

#include "core/util/config_error.h"
#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <ctime>
#include <filesystem>

#include "core/util/logging.h"

namespace birdseye::record {

bool RecorderOptions::Check(std::string* why) const {
  if (dir.empty()) {
    if (why) *why = "recording folder: expected a path, got \"\"";
    return false;
  }
  if (!(segment_seconds > 0)) {
    if (why) *why = "--segment-seconds: expected > 0 s, got " + util::FormatNumber(segment_seconds);
    return false;
  }
  return mcap.Check(why);
}

Recorder::Recorder(const RecorderOptions& options) : options_(options) {}
Recorder::~Recorder() { Close(); }

bool Recorder::Start(std::string* why) {
  std::error_code ec;
  std::filesystem::create_directories(options_.dir, ec);
  if (ec) {
    if (why) *why = options_.dir + ": cannot create the folder: " + ec.message();
    return false;
  }
  return OpenSegment(0, why);
}

bool Recorder::OpenSegment(int64_t start_ns, std::string* why) {
  if (writer_) writer_->Close();
  // The opening time to the millisecond: segments of two runs sharing a folder (a restart, a
  // second aggregator) then sort by when they were opened, not run by run.
  const auto wall = std::chrono::system_clock::now();
  const std::time_t now = std::chrono::system_clock::to_time_t(wall);
  const int ms = static_cast<int>(
      std::chrono::duration_cast<std::chrono::milliseconds>(wall.time_since_epoch()).count() % 1000);
  std::tm tm{};
  gmtime_r(&now, &tm);
  char stem[128];
  std::snprintf(stem, sizeof(stem), "%s_%04d%02d%02d-%02d%02d%02d.%03d_%04d", options_.prefix.c_str(), tm.tm_year + 1900,
                tm.tm_mon + 1, tm.tm_mday, tm.tm_hour, tm.tm_min, tm.tm_sec, ms, index_++);
  // Never truncate a recording: another aggregator (or a restart within the same millisecond)
  // may have taken the name, so the name is reserved with O_EXCL and a suffix _1, _2 ... added
  // until one is free ("STEM.mcap" sorts before "STEM_1.mcap").
  std::string path;
  for (int n = 0;; ++n) {
    path = (std::filesystem::path(options_.dir) / (std::string(stem) + (n ? "_" + std::to_string(n) : "") + ".mcap")).string();
    const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_EXCL, 0644);
    if (fd >= 0) {
      ::close(fd);
      break;
    }
    if (errno != EEXIST || n >= 999) {
      if (why) *why = path + ": cannot create the segment: " + std::strerror(errno);
      return false;
    }
  }
  writer_ = std::make_unique<McapWriter>(options_.mcap);
  if (!writer_->Open(path, why)) return false;
  segments_.push_back(path);
  segment_start_ns_ = start_ns;
  segment_has_time_ = start_ns != 0;
  for (auto& c : channels_) {
    const uint16_t schema = writer_->AddSchema(c.schema_name, c.schema_encoding, c.schema_data);
    c.id = writer_->AddChannel(schema, c.topic, c.message_encoding);
  }
  return true;
}

int Recorder::AddChannel(const std::string& topic, const std::string& schema_name, const std::string& schema_encoding,
                         const std::string& schema_data, const std::string& message_encoding) {
  ChannelSpec c{topic, schema_name, schema_encoding, schema_data, message_encoding, 0};
  if (writer_) {
    const uint16_t schema = writer_->AddSchema(schema_name, schema_encoding, schema_data);
    c.id = writer_->AddChannel(schema, topic, message_encoding);
  }
  channels_.push_back(c);
  return static_cast<int>(channels_.size()) - 1;
}

void Recorder::Write(int channel, int64_t log_time_ns, int64_t publish_time_ns, const std::string& data) {
  if (!writer_ || channel < 0 || channel >= static_cast<int>(channels_.size())) return;
  if (!segment_has_time_) {
    segment_start_ns_ = log_time_ns;
    segment_has_time_ = true;
  } else if (static_cast<double>(log_time_ns - segment_start_ns_) >= options_.segment_seconds * 1e9) {
    std::string why;
    if (!OpenSegment(log_time_ns, &why)) {
      BE_LOG_ERROR("recorder: {}", why);
      return;
    }
  }
  writer_->Write(channels_[channel].id, static_cast<uint64_t>(log_time_ns), static_cast<uint64_t>(publish_time_ns), data);
  ++messages_;
}

void Recorder::Flush() {
  if (writer_) writer_->Flush();
}

void Recorder::Close() {
  if (writer_) writer_->Close();
  writer_.reset();
}

}  // namespace birdseye::record
