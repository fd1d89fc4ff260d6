#include "node/node_run.h"

#include <chrono>
#include <cstdio>
#include <memory>

#include "core/field/field_layout.h"
#include "core/util/error.h"
#include "core/util/logging.h"
#include "core/vision/zone.h"
#include "node/jsonl_writer.h"

namespace birdseye::node {

int Run(const NodeOptions& o, NodeSummary* summary_out) {
  NodeSummary summary;
  std::unique_ptr<JsonlWriter> writer;
  std::unique_ptr<FrameSource> source;
  std::unique_ptr<pipeline::ZonePipeline> pipe;
  vision::Zone zone;
  try {
    if (!o.pipeline.Check()) throw util::ConfigError("birdseye-node", "options", "detector, refiner or mapper options out of range");
    zone = vision::LoadZone(o.zone_path);
    const field::FieldLayout layout = field::LoadFieldLayout(o.field_path);
    if (o.pipeline.mapper.mode == vision::MappingMode::kFloorHomography && !zone.polygon_from_image) {
      throw util::ConfigError(o.zone_path, "polygon_from_image",
                              "--mapping homography needs the floor homography (register with at least 4 floor tags)");
    }
    if (o.output.rfind("jsonl:", 0) != 0) {
      throw util::ConfigError(o.output, "", "unknown output, expected jsonl:FILE (jsonl:- for standard output)");
    }
    source = OpenSource(o.source, o.source_options);
    writer = std::make_unique<JsonlWriter>(o.output.substr(6));
    pipe = std::make_unique<pipeline::ZonePipeline>(zone, layout, o.pipeline);
    BE_LOG_INFO("zone '{}' (calibration {}, {} {}x{}), source {}, mapping {}", zone.name, zone.calibration_id,
                geometry::ToString(zone.camera.model), zone.camera.width, zone.camera.height, source->Describe(),
                vision::ToString(o.pipeline.mapper.mode));
  } catch (const util::ConfigError& e) {
    std::fprintf(stderr, "birdseye-node: error: %s\n", e.what());
    return 2;
  }

  const auto start = std::chrono::steady_clock::now();
  auto last_log = start;
  while (o.max_frames < 0 || static_cast<int64_t>(summary.frames) < o.max_frames) {
    SourceResult next = source->Next();
    if (next.status == SourceResult::Status::kEnd) break;
    if (next.status == SourceResult::Status::kBadFrame) {
      ++summary.bad_frames;
      BE_LOG_ERROR("{}; skipped", next.error);
      continue;
    }
    pipeline::FeedError error;
    const auto result = pipe->Feed(next.frame, &error);
    if (error == pipeline::FeedError::kSizeMismatch) {
      std::fprintf(stderr,
                   "birdseye-node: error: %s: camera.image_width, camera.image_height: the zone is calibrated for "
                   "%dx%d but frame '%s' from %s is %dx%d\n",
                   o.zone_path.c_str(), zone.camera.width, zone.camera.height, next.frame.source.c_str(),
                   source->Describe().c_str(), next.frame.gray.cols, next.frame.gray.rows);
      return 2;
    }
    if (error != pipeline::FeedError::kNone) {
      ++summary.bad_frames;
      BE_LOG_ERROR("frame '{}': {}; skipped", next.frame.source, pipeline::ToString(error));
      continue;
    }
    writer->Write(FrameToJson(result, summary.frames));
    ++summary.frames;
    summary.detections += result.robots.size();
    const auto now = std::chrono::steady_clock::now();
    if (now - last_log > std::chrono::seconds(5)) {
      last_log = now;
      BE_LOG_INFO("{} frames, {} detections, {:.1f} fps", summary.frames, summary.detections,
                  summary.frames / std::chrono::duration<double>(now - start).count());
    }
  }
  summary.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  summary.dropped = source->dropped();
  BE_LOG_INFO("done: {} frames, {} robot detections, {} unreadable, {} dropped, {:.1f} fps", summary.frames,
              summary.detections, summary.bad_frames, summary.dropped,
              summary.seconds > 0 ? summary.frames / summary.seconds : 0.0);
  if (summary_out) *summary_out = summary;
  return summary.bad_frames > 0 ? 3 : 0;
}

}  // namespace birdseye::node
