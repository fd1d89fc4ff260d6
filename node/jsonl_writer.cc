#include "node/jsonl_writer.h"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <vector>

#include "core/util/config_error.h"
#include "core/util/logging.h"

namespace birdseye::node {

nlohmann::json FrameToJson(const pipeline::ZoneFrameResult& r, uint64_t frame_index) {
  using nlohmann::json;
  json detections = json::array();
  for (const auto& d : r.robots) {
    json corners = json::array();
    for (const auto& c : d.corners.pixels) corners.push_back({c.x(), c.y()});
    const auto& p = d.pose;
    detections.push_back({{"tag", d.tag},
                          {"robot", d.robot},
                          {"x", p.x},
                          {"y", p.y},
                          {"yaw", p.yaw},
                          {"cov", {p.cov_xy(0, 0), p.cov_xy(0, 1), p.cov_xy(1, 0), p.cov_xy(1, 1)}},
                          {"yaw_var", p.yaw_var},
                          {"height", p.height},
                          {"corners_px", corners},
                          {"decision_margin", d.detection.decision_margin},
                          {"hamming", d.detection.hamming},
                          {"refined", d.corners.refined},
                          {"t", d.t_capture_ns * 1e-9}});
  }
  return {{"frame", frame_index}, {"seq", r.seq},           {"source", r.source},
          {"t_capture_ns", r.t_capture_ns}, {"detect_ms", r.detect_ms}, {"map_ms", r.map_ms},
          {"detections", detections},       {"known_tags", r.known_tags}, {"unknown_tags", r.unknown_tags}};
}

bool JsonlWriterOptions::Check(std::string* why) const {
  auto fail = [why](const std::string& reason) { return util::Reject(why, reason); };
  if (path == "-" && (max_bytes > 0 || keep > 0)) {
    return fail(std::string(max_bytes > 0 ? "--output-max-bytes" : "--output-keep") +
                ": standard output (jsonl:-) is never rotated; give jsonl:FILE");
  }
  if (keep < 0) return fail("--output-keep: expected >= 0 files (0: keep all), got " + std::to_string(keep));
  if (keep > 0 && max_bytes == 0) return fail("--output-keep: needs --output-max-bytes (files are rotated by size)");
  return true;
}

namespace {
namespace fs = std::filesystem;

// path without a trailing ".jsonl": what rotated names start with.
std::string Stem(const std::string& path) {
  const std::string ext = ".jsonl";
  return path.size() > ext.size() && path.compare(path.size() - ext.size(), ext.size(), ext) == 0
             ? path.substr(0, path.size() - ext.size())
             : path;
}

// The rotated files of path already on disk, by index (ascending): STEM.NNNN.jsonl, NNNN >= 4 digits.
std::vector<std::pair<uint64_t, std::string>> RotatedFiles(const std::string& path) {
  const fs::path stem(Stem(path));
  const std::string head = stem.filename().string() + ".";
  const fs::path dir = stem.parent_path().empty() ? fs::path(".") : stem.parent_path();
  std::vector<std::pair<uint64_t, std::string>> out;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    const std::string name = e.path().filename().string();
    if (name.size() < head.size() + 4 + 6 || name.compare(0, head.size(), head) != 0 ||
        name.compare(name.size() - 6, 6, ".jsonl") != 0) {
      continue;
    }
    const std::string digits = name.substr(head.size(), name.size() - head.size() - 6);
    if (digits.size() < 4 || digits.size() > 18 ||
        !std::all_of(digits.begin(), digits.end(), [](char c) { return std::isdigit(static_cast<unsigned char>(c)); })) {
      continue;
    }
    out.emplace_back(std::stoull(digits), (stem.parent_path() / name).string());
  }
  std::sort(out.begin(), out.end());
  return out;
}
}  // namespace

std::string RotatedPath(const std::string& path, uint64_t index) {
  char number[32];
  std::snprintf(number, sizeof(number), ".%04llu.jsonl", static_cast<unsigned long long>(index));
  return Stem(path) + number;
}

JsonlWriter::JsonlWriter(const JsonlWriterOptions& options) : options_(options) {
  std::string why;
  if (!options_.Check(&why)) throw util::ConfigError(options_.path, "", why);
  current_path_ = options_.path;
  if (options_.path == "-") {
    file_ = stdout;
    return;
  }
  if (options_.max_bytes > 0) {
    const auto existing = RotatedFiles(options_.path);
    index_ = existing.empty() ? 0 : existing.back().first + 1;  // a restart continues, never overwrites
    if (!OpenRotated(&why)) throw util::ConfigError(options_.path, "", why);
    return;
  }
  file_ = std::fopen(options_.path.c_str(), "w");
  if (!file_) throw util::ConfigError(options_.path, "", "cannot open the output file for writing");
  owned_ = true;
}

bool JsonlWriter::OpenRotated(std::string* why) {
  if (owned_ && file_) std::fclose(file_);
  file_ = nullptr;
  owned_ = false;
  bytes_ = 0;
  for (int tries = 0;; ++tries, ++index_) {
    const std::string path = RotatedPath(options_.path, index_);
    const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
    if (fd >= 0) {
      file_ = ::fdopen(fd, "w");
      if (!file_) {
        ::close(fd);
        break;
      }
      owned_ = true;
      current_path_ = path;
      Retain();
      return true;
    }
    if (errno != EEXIST || tries >= 1000) break;
  }
  if (why) *why = "cannot create " + RotatedPath(options_.path, index_) + ": " + std::strerror(errno);
  return false;
}

void JsonlWriter::Retain() {
  if (options_.keep <= 0) return;
  const auto files = RotatedFiles(options_.path);
  // Oldest first, the open one (the highest index) never among them.
  size_t left = files.size();
  for (const auto& [index, path] : files) {
    if (left <= static_cast<size_t>(options_.keep) || index >= index_) break;
    std::error_code ec;
    const auto bytes = fs::file_size(path, ec);
    if (fs::remove(path, ec)) {
      BE_LOG_INFO("jsonl output: deleted {} ({} bytes) for --output-keep {}", path, bytes, options_.keep);
    } else {
      BE_LOG_WARN("jsonl output: cannot delete {}: {}", path, ec.message());
    }
    --left;
  }
}

JsonlWriter::~JsonlWriter() {
  if (owned_ && file_) std::fclose(file_);
}

void JsonlWriter::Write(const nlohmann::json& line) {
  const std::string text = line.dump() + "\n";
  if (options_.max_bytes > 0 && (!file_ || (bytes_ > 0 && bytes_ + text.size() > options_.max_bytes))) {
    ++index_;
    std::string why;
    if (!OpenRotated(&why)) {
      if (dropped_lines_++ % 1000 == 0) BE_LOG_ERROR("jsonl output: {}; {} line(s) dropped", why, dropped_lines_);
      return;
    }
  }
  if (!file_) {
    ++dropped_lines_;
    return;
  }
  std::fwrite(text.data(), 1, text.size(), file_);
  std::fflush(file_);
  bytes_ += text.size();
}

}  // namespace birdseye::node
