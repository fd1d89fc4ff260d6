#include "node/jsonl_writer.h"

#include "core/util/config_error.h"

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
                          {"refined", d.corners.refined}});
  }
  return {{"frame", frame_index}, {"seq", r.seq},           {"source", r.source},
          {"t_capture_ns", r.t_capture_ns}, {"detect_ms", r.detect_ms}, {"map_ms", r.map_ms},
          {"detections", detections},       {"known_tags", r.known_tags}, {"unknown_tags", r.unknown_tags}};
}

JsonlWriter::JsonlWriter(const std::string& path) {
  if (path == "-") {
    file_ = stdout;
    return;
  }
  file_ = std::fopen(path.c_str(), "w");
  if (!file_) throw util::ConfigError(path, "", "cannot open the output file for writing");
  owned_ = true;
}

JsonlWriter::~JsonlWriter() {
  if (owned_ && file_) std::fclose(file_);
}

void JsonlWriter::Write(const nlohmann::json& line) {
  const std::string text = line.dump() + "\n";
  std::fwrite(text.data(), 1, text.size(), file_);
  std::fflush(file_);
}

}  // namespace birdseye::node
