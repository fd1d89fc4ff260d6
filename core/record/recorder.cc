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
#include <set>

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
  if (!(retry_initial_s > 0) || !(retry_max_s >= retry_initial_s)) {
    if (why) *why = "recorder retry: expected 0 < retry_initial_s <= retry_max_s, got " + util::FormatNumber(retry_initial_s) +
                    " and " + util::FormatNumber(retry_max_s);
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

Recorder::Recorder(const RecorderOptions& options, std::function<int64_t()> wall_ns, std::function<int64_t()> mono_ns)
    : options_(options), wall_ns_(std::move(wall_ns)), mono_ns_(std::move(mono_ns)) {}
Recorder::~Recorder() { Close(); }

namespace {

// Errors of a disk that is full or failing, which may go away (space freed, the disk back):
// the rest (permissions, a read-only mount, a file in the way) are the configuration's.
bool IsDiskFault(const std::error_code& ec) {
  return ec.value() == ENOSPC || ec.value() == EDQUOT || ec.value() == EIO;
}

}  // namespace

bool Recorder::Start(std::string* why) {
  std::error_code ec;
  if (std::filesystem::exists(options_.dir, ec) && !std::filesystem::is_directory(options_.dir, ec)) {
    if (why) *why = options_.dir + ": not a folder";
    return false;
  }
  ec.clear();
  std::filesystem::create_directories(options_.dir, ec);
  if (ec && !IsDiskFault(ec)) {
    if (why) *why = options_.dir + ": cannot create the folder: " + ec.message();
    return false;
  }
  if (!ec && ::access(options_.dir.c_str(), W_OK | X_OK) != 0) {
    if (why) *why = options_.dir + ": cannot write in the folder: " + std::strerror(errno);
    return false;
  }
  std::string open_why = ec ? options_.dir + ": cannot create the folder: " + ec.message() : "";
  if (!ec && OpenSegment(0, &open_why)) return true;
  // A full disk at start: earlier runs' segments past --keep/--max-bytes make room first; if
  // that is not enough, the outage begins now as for a failure while recording (a warning,
  // messages held in the buffer, a segment tried with back-off).
  ScanClosed();
  if (OpenSegment(0, &open_why)) return true;
  outage_reason_ = open_why;
  Fail();
  return true;
}

void Recorder::CloseSegment() {
  if (writer_) {
    writer_->Flush();
    // A chunk that did not make it (the disk filled as it was written) goes back to the buffer.
    std::vector<McapMessage> unwritten = writer_->TakeUnwritten();
    messages_ -= std::min<uint64_t>(messages_, unwritten.size());
    for (auto it = unwritten.rbegin(); it != unwritten.rend(); ++it) {
      // The writer's channel ids are 1 + the recorder's index: OpenSegment and AddChannel add them in order.
      Buffer({static_cast<int>(it->channel_id) - 1, static_cast<int64_t>(it->log_time_ns),
              static_cast<int64_t>(it->publish_time_ns), std::move(it->data)},
             true);
    }
    const bool failed_before = writer_->failed();
    if (!writer_->Close() && !failed_before) {
      // Its messages are in it; only the summary (or the fsync) failed.
      ++faults_.write_errors;
      BE_LOG_WARN("recorder: {}; the segment is closed without its summary and reads up to where it ends", writer_->error());
    }
  }
  writer_.reset();
  if (lock_fd_ >= 0) ::close(lock_fd_);  // releases the flock
  lock_fd_ = -1;
}

bool Recorder::OpenSegment(int64_t start_ns, std::string* why) {
  CloseSegment();
  // The folder may have gone with its disk (a USB stick unmounted): make it again.
  std::error_code ec;
  std::filesystem::create_directories(options_.dir, ec);
  // The opening time to the millisecond: segments of two runs sharing a folder (a restart, a
  // second aggregator) then sort by when they were opened, not run by run.
  const int64_t wall_ms = wall_ns_() / 1'000'000;
  const std::time_t now = static_cast<std::time_t>(wall_ms / 1000);
  const int ms = static_cast<int>(wall_ms % 1000);
  std::tm tm{};
  gmtime_r(&now, &tm);
  char stem[128];
  std::snprintf(stem, sizeof(stem), "%s_%04d%02d%02d-%02d%02d%02d.%03d_%04d", options_.prefix.c_str(), tm.tm_year + 1900,
                tm.tm_mon + 1, tm.tm_mday, tm.tm_hour, tm.tm_min, tm.tm_sec, ms, index_);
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
  bool ok = writer_->Open(path, why);
  for (auto& c : channels_) {
    if (!ok) break;
    const uint16_t schema = writer_->AddSchema(c.schema_name, c.schema_encoding, c.schema_data);
    c.id = writer_->AddChannel(schema, c.topic, c.message_encoding);
    ok = !writer_->failed();
  }
  if (!ok) {
    // A segment that could not take even its header (a full disk): leave no file behind, so
    // that retrying does not litter the folder.
    if (why && writer_->failed()) *why = writer_->error();
    writer_->Close();
    writer_.reset();
    ::close(lock_fd_);
    lock_fd_ = -1;
    std::filesystem::remove(path, ec);
    return false;
  }
  ++index_;
  segments_.push_back(path);
  segment_start_ns_ = start_ns;
  segment_has_time_ = start_ns != 0;
  WarnIfClockWentBack(path);
  ScanClosed();
  return true;
}

void Recorder::WarnIfClockWentBack(const std::string& path) {
  if (clock_warned_) return;
  const std::string name = std::filesystem::path(path).filename().string();
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator(options_.dir, ec)) {
    const std::string other = e.path().filename().string();
    if (other > name && IsSegmentName(other, options_.prefix)) {
      clock_warned_ = true;
      BE_LOG_WARN(
          "recorder: the new segment {} sorts before the existing {}: the wall clock is behind the one that named it (set "
          "back, or a Pi without a real-time clock before NTP); retention deletes earlier runs' segments first, then this "
          "run's in the order it wrote them",
          name, other);
      return;
    }
  }
}

void Recorder::ScanClosed() {
  closed_.clear();
  closed_bytes_ = 0;
  if (options_.keep <= 0 && options_.max_bytes == 0) return;
  std::error_code ec;
  const std::set<std::string> own(segments_.begin(), segments_.end());
  std::vector<std::string> others;
  for (const auto& e : std::filesystem::directory_iterator(options_.dir, ec)) {
    const std::string name = e.path().filename().string();
    const std::string path = (std::filesystem::path(options_.dir) / name).string();
    if (!own.count(path) && IsSegmentName(name, options_.prefix) && e.is_regular_file(ec)) others.push_back(path);
  }
  // Earlier runs' (and other recorders') segments were all opened before this run's: they go
  // first, in name order (the fixed-width UTC stamp makes it opening order while the clock was
  // sane); then this run's own in the order it opened them, whatever the clock said.
  std::sort(others.begin(), others.end());
  for (size_t i = 0; i + 1 < segments_.size(); ++i) others.push_back(segments_[i]);
  for (const auto& path : others) {
    const auto bytes = std::filesystem::file_size(path, ec);
    if (ec) continue;  // deleted already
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

bool Recorder::WriteNow(int channel, int64_t log_time_ns, int64_t publish_time_ns, const std::string& data) {
  if (!writer_) return false;
  const int64_t now_ns = options_.segment_clock == SegmentClock::kMonotonic ? mono_ns_() : log_time_ns;
  if (!segment_has_time_) {
    segment_start_ns_ = now_ns;
    segment_has_time_ = true;
  } else if (static_cast<double>(now_ns - segment_start_ns_) >= options_.segment_seconds * 1e9) {
    if (!writer_->Flush()) return false;
    std::string why;
    if (!OpenSegment(now_ns, &why)) {
      outage_reason_ = why;
      return false;
    }
  }
  if (!writer_->Write(channels_[channel].id, static_cast<uint64_t>(log_time_ns), static_cast<uint64_t>(publish_time_ns), data)) {
    return false;
  }
  ++messages_;
  if (options_.max_bytes > 0 && !closed_.empty() && closed_bytes_ + writer_->bytes_written() > options_.max_bytes) Retain();
  return true;
}

void Recorder::Buffer(Pending message, bool front) {
  if (buffer_bytes_ + message.data.size() > options_.buffer_bytes) {
    ++faults_.dropped_messages;
    ++outage_dropped_;
    return;
  }
  buffer_bytes_ += message.data.size();
  if (front) {
    buffer_.push_front(std::move(message));
  } else {
    buffer_.push_back(std::move(message));
  }
}

void Recorder::Fail() {
  if (writer_ && writer_->failed()) outage_reason_ = writer_->error();
  CloseSegment();  // cut back to its last whole record; its unwritten chunk to the buffer's front
  ++faults_.write_errors;
  const int64_t now = mono_ns_();
  if (!faults_.in_outage) {
    faults_.in_outage = true;
    ++faults_.outages;
    outage_start_ns_ = now;
    outage_dropped_ = 0;
    retry_wait_s_ = options_.retry_initial_s;
    BE_LOG_WARN("recorder: {}; recording paused: messages are held in memory (up to {} bytes, --record-buffer) and "
                "a new segment is tried after {} s, then every {} s at most",
                outage_reason_, options_.buffer_bytes, options_.retry_initial_s, options_.retry_max_s);
  } else {
    retry_wait_s_ = std::min(retry_wait_s_ * 2, options_.retry_max_s);
    BE_LOG_DEBUG("recorder: {}; next attempt in {} s", outage_reason_, retry_wait_s_);
  }
  next_retry_ns_ = now + static_cast<int64_t>(retry_wait_s_ * 1e9);
}

void Recorder::Retry() {
  if (!faults_.in_outage || mono_ns_() < next_retry_ns_) return;
  std::string why;
  if (!OpenSegment(0, &why)) {
    outage_reason_ = why;
    Fail();
    return;
  }
  const uint64_t held = buffer_.size();
  while (!buffer_.empty()) {
    Pending m = std::move(buffer_.front());
    buffer_.pop_front();
    buffer_bytes_ -= m.data.size();
    if (!WriteNow(m.channel, m.log_time_ns, m.publish_time_ns, m.data)) {
      Buffer(std::move(m), true);
      Fail();
      return;
    }
    if (writer_->failed()) {
      Fail();
      return;
    }
  }
  const int64_t now = mono_ns_();
  faults_.in_outage = false;
  faults_.outage_seconds += (now - outage_start_ns_) * 1e-9;
  BE_LOG_WARN("recorder: recording again in {} after {:.1f} s: {} held messages written, {} dropped (buffer full), {} "
              "write errors in all",
              writer_->path(), (now - outage_start_ns_) * 1e-9, held, outage_dropped_, faults_.write_errors);
}

void Recorder::Write(int channel, int64_t log_time_ns, int64_t publish_time_ns, const std::string& data) {
  if (channel < 0 || channel >= static_cast<int>(channels_.size())) return;
  if (faults_.in_outage) Retry();  // the buffer goes out first, so order is kept
  if (faults_.in_outage) {
    Buffer({channel, log_time_ns, publish_time_ns, data}, false);
    return;
  }
  const bool accepted = WriteNow(channel, log_time_ns, publish_time_ns, data);
  if (!accepted) Buffer({channel, log_time_ns, publish_time_ns, data}, false);
  if (!accepted || (writer_ && writer_->failed())) Fail();
}

void Recorder::Flush() {
  if (faults_.in_outage) {
    Retry();
  } else if (writer_ && !writer_->Flush()) {
    Fail();
  }
}

void Recorder::Close() {
  if (writer_ && !faults_.in_outage && !writer_->Flush()) Fail();
  if (faults_.in_outage) {
    next_retry_ns_ = 0;  // one last attempt, whatever the back-off says
    Retry();
  }
  if (faults_.in_outage) {
    faults_.in_outage = false;
    faults_.outage_seconds += (mono_ns_() - outage_start_ns_) * 1e-9;
    if (!buffer_.empty()) {
      BE_LOG_ERROR("recorder: {} held messages lost at close: {}", buffer_.size(), outage_reason_);
      faults_.dropped_messages += buffer_.size();
    }
    buffer_.clear();
    buffer_bytes_ = 0;
  }
  CloseSegment();
}

RecorderFaults Recorder::faults() const {
  RecorderFaults f = faults_;
  if (f.in_outage) f.outage_seconds += (mono_ns_() - outage_start_ns_) * 1e-9;
  f.buffered_messages = buffer_.size();
  f.buffered_bytes = buffer_bytes_;
  return f;
}

}  // namespace birdseye::record
