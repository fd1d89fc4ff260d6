#pragma once
// The node's JSON-lines output: one object per frame, flushed line by line so that a crash or a
// kill loses at most the line being written.
//
// {"frame": index, "seq": n, "source": "<file name>", "t_capture_ns": ns, "detect_ms": ms,
//  "map_ms": ms, "detections": [{"tag": id, "robot": "name", "x": m, "y": m, "yaw": rad,
//  "cov": [xx, xy, yx, yy] (m^2), "yaw_var": rad^2, "height": m, "corners_px": [[u, v] x4],
//  "decision_margin": d, "hamming": h, "refined": bool, "t": s}], "known_tags": [...], "unknown_tags": [...]}
//
// Times (node clock; the source's for file sources): the frame's t_capture_ns is the start of row
// 0's exposure (ns); a detection's "t" is its own capture instant in seconds, the frame's time +
// the tag centre's row / (rows - 1) x readout time + exposure / 2 (core/pipeline/capture_time.h),
// so robots on one frame of a rolling-shutter camera carry different times.
//
// Rotation (--output-max-bytes): FILE.jsonl is written as FILE.0000.jsonl, FILE.0001.jsonl ... (a
// name without .jsonl gets .NNNN.jsonl appended), a new file started before a line would take the
// open one past max_bytes; numbering continues after the highest such file already there, so a
// restart never overwrites. --output-keep N deletes the oldest of these files beyond N (the open
// one included), each logged at info; no other file is touched. Standard output never rotates.
#include <cstdint>
#include <cstdio>
#include <string>

#include <nlohmann/json.hpp>

#include "core/pipeline/zone_pipeline.h"

namespace birdseye::node {

nlohmann::json FrameToJson(const pipeline::ZoneFrameResult& result, uint64_t frame_index);

struct JsonlWriterOptions {
  std::string path;        // the output file, "-" for standard output
  uint64_t max_bytes = 0;  // --output-max-bytes: bytes per file before the next one (0: one file, not rotated)
  int keep = 0;            // --output-keep: rotated files kept, the open one included (0: all)
  // False with *why naming --output-max-bytes or --output-keep when given for standard output,
  // --output-keep without --output-max-bytes, or keep < 0.
  bool Check(std::string* why = nullptr) const;
};

// The name of rotated file `index` of path: "out/z.jsonl", 3 -> "out/z.0003.jsonl".
std::string RotatedPath(const std::string& path, uint64_t index);

// Writes lines to a file ("-": standard output), rotated as options say. Not thread-safe.
class JsonlWriter {
 public:
  // Throws util::ConfigError naming the path when it cannot be opened (or options are bad).
  explicit JsonlWriter(const std::string& path) : JsonlWriter(JsonlWriterOptions{path}) {}
  explicit JsonlWriter(const JsonlWriterOptions& options);
  ~JsonlWriter();
  JsonlWriter(const JsonlWriter&) = delete;
  JsonlWriter& operator=(const JsonlWriter&) = delete;
  // Writes one line and flushes it; when the next rotated file cannot be created the line is
  // dropped and counted (logged at a limited rate), never thrown.
  void Write(const nlohmann::json& line);
  // The file being written ("-" for standard output).
  const std::string& current_path() const { return current_path_; }
  uint64_t dropped_lines() const { return dropped_lines_; }

 private:
  // Opens rotated file index_ (or the next free one); false with *why.
  bool OpenRotated(std::string* why);
  // Deletes the oldest rotated files beyond options_.keep.
  void Retain();
  JsonlWriterOptions options_;
  FILE* file_ = nullptr;
  bool owned_ = false;
  std::string current_path_;
  uint64_t index_ = 0;   // of the open rotated file
  uint64_t bytes_ = 0;   // written to the open file
  uint64_t dropped_lines_ = 0;
};

}  // namespace birdseye::node
