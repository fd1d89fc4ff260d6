#include "core/record/recorder.h"

#include "core/util/config_error.h"
#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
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
  if (prefix.empty() || prefix.find('/') != std::string::npos) {
    if (why) *why = "recording prefix: expected a file-name stem without '/', got \"" + prefix + "\"";
    return false;
  }
  if (keep < 0) {
    if (why) *why = "--keep: expected >= 0 segments (0: keep all), got " + std::to_string(keep);
    return false;
  }
  return mcap.Check(why);
}

bool IsSegmentName(const std::string& name, const std::string& prefix) {
  if (name.compare(0, prefix.size() + 1, prefix + "_") != 0) return false;
  // D: a digit; the rest literally. Then more index digits, an optional _N and .mcap.
  static const std::string kStamp = "DDDDDDDD-DDDDDD.DDD_DDDD";
  size_t i = prefix.size() + 1;
  auto digit = [&](size_t at) { return at < name.size() && std::isdigit(static_cast<unsigned char>(name[at])); };
  for (const char p : kStamp) {
    if (i >= name.size() || (p == 'D' ? !digit(i) : name[i] != p)) return false;
    ++i;
  }
  while (digit(i)) ++i;
  if (i < name.size() && name[i] == '_' && digit(i + 1)) {
    ++i;
    while (digit(i)) ++i;
  }
  return name.compare(i, std::string::npos, ".mcap") == 0;
}

Recorder::Recorder(const RecorderOptions& options, std::function<int64_t()> wall_ns)
    : options_(options), wall_ns_(std::move(wall_ns)) {}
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

void Recorder::CloseSegment() {
  if (writer_) writer_->Close();
  writer_.reset();
  if (lock_fd_ >= 0) ::close(lock_fd_);  // releases the flock
  lock_fd_ = -1;
}

bool Recorder::OpenSegment(int64_t start_ns, std::string* why) {
  CloseSegment();
  // The opening time to the millisecond: segments of two runs sharing a folder (a restart, a
  // second aggregator) then sort by when they were opened, not run by run.
  const int64_t wall_ms = wall_ns_() / 1'000'000;
  const std::time_t now = static_cast<std::time_t>(wall_ms / 1000);
  const int ms = static_cast<int>(wall_ms % 1000);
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
    const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
    if (fd >= 0) {
      ::flock(fd, LOCK_EX | LOCK_NB);  // a fresh file: nobody else holds it
      lock_fd_ = fd;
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
  ScanClosed();
  return true;
}

void Recorder::ScanClosed() {
  closed_.clear();
  closed_bytes_ = 0;
  if (options_.keep <= 0 && options_.max_bytes == 0) return;
  std::error_code ec;
  std::vector<std::string> names;
  for (const auto& e : std::filesystem::directory_iterator(options_.dir, ec)) {
    const std::string name = e.path().filename().string();
    if (e.path() != std::filesystem::path(writer_->path()) && IsSegmentName(name, options_.prefix) &&
        e.is_regular_file(ec)) {
      names.push_back(name);
    }
  }
  // The name's fixed-width UTC stamp makes name order opening order.
  std::sort(names.begin(), names.end());
  for (const auto& name : names) {
    const std::string path = (std::filesystem::path(options_.dir) / name).string();
    const auto bytes = std::filesystem::file_size(path, ec);
    if (ec) continue;
    closed_.push_back({path, bytes});
    closed_bytes_ += bytes;
  }
  Retain();
}

void Recorder::Retain() {
  const auto over_keep = [&] { return options_.keep > 0 && closed_.size() + 1 > static_cast<size_t>(options_.keep); };
  const auto over_bytes = [&] {
    return options_.max_bytes > 0 && closed_bytes_ + (writer_ ? writer_->bytes_written() : 0) > options_.max_bytes;
  };
  while (!closed_.empty() && (over_keep() || over_bytes())) {
    const std::string reason =
        over_keep() ? "--keep " + std::to_string(options_.keep) : "--max-bytes " + std::to_string(options_.max_bytes);
    const ClosedSegment oldest = closed_.front();
    closed_.pop_front();
    closed_bytes_ -= oldest.bytes;
    // Another recorder (same folder and prefix) still writing this one holds its lock: leave it.
    const int fd = ::open(oldest.path.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0) continue;  // gone already
    const bool in_use = ::flock(fd, LOCK_EX | LOCK_NB) != 0;
    std::error_code ec;
    if (!in_use) std::filesystem::remove(oldest.path, ec);
    ::close(fd);
    if (in_use) {
      BE_LOG_WARN("recorder: {} is open in another recorder; not deleted", oldest.path);
    } else if (ec) {
      BE_LOG_WARN("recorder: cannot delete {}: {}", oldest.path, ec.message());
    } else {
      ++deleted_segments_;
      BE_LOG_INFO("recorder: deleted {} ({} bytes) for {}", oldest.path, oldest.bytes, reason);
    }
  }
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
  if (options_.max_bytes > 0 && !closed_.empty() && closed_bytes_ + writer_->bytes_written() > options_.max_bytes) Retain();
}

void Recorder::Flush() {
  if (writer_) writer_->Flush();
}

void Recorder::Close() { CloseSegment(); }

}  // namespace birdseye::record
