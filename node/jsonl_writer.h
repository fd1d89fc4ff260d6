#pragma once
// The node's JSON-lines output: one object per frame, flushed line by line so that a crash or a
// kill loses at most the line being written.
//
// {"frame": index, "seq": n, "source": "<file name>", "t_capture_ns": ns, "detect_ms": ms,
//  "map_ms": ms, "detections": [{"tag": id, "robot": "name", "x": m, "y": m, "yaw": rad,
//  "cov": [xx, xy, yx, yy] (m^2), "yaw_var": rad^2, "height": m, "corners_px": [[u, v] x4],
//  "decision_margin": d, "hamming": h, "refined": bool}], "known_tags": [...], "unknown_tags": [...]}
#include <cstdio>
#include <string>

#include <nlohmann/json.hpp>

#include "core/pipeline/zone_pipeline.h"

namespace birdseye::node {

nlohmann::json FrameToJson(const pipeline::ZoneFrameResult& result, uint64_t frame_index);

// Writes lines to a file ("-": standard output). Not thread-safe.
class JsonlWriter {
 public:
  // Throws util::ConfigError naming the path when it cannot be opened.
  explicit JsonlWriter(const std::string& path);
  ~JsonlWriter();
  JsonlWriter(const JsonlWriter&) = delete;
  JsonlWriter& operator=(const JsonlWriter&) = delete;
  void Write(const nlohmann::json& line);

 private:
  FILE* file_ = nullptr;
  bool owned_ = false;
};

}  // namespace birdseye::node
