#include "node/node_run.h"

#include <chrono>
#include <cstdio>
#include <memory>

#include "core/field/field_layout.h"
#include "core/util/config_error.h"
#include "core/util/logging.h"
#include "core/vision/zone.h"
#include "node/aggregator_link.h"
#include "node/frame_message.h"
#include "node/jsonl_writer.h"

#include <zmq.hpp>

#include "core/wire/wire.h"
#include "core/util/clock.h"

#include <cmath>
#include <fstream>
#include <thread>

namespace birdseye::node {
namespace {

// CPU temperature in degrees Celsius where the platform exposes it (a Pi does), else NaN.
double CpuTemperature() {
  std::ifstream in("/sys/class/thermal/thermal_zone0/temp");
  double milli;
  return in >> milli ? milli / 1000.0 : std::nan("");
}

double LoadAverage() {
  std::ifstream in("/proc/loadavg");
  double load;
  return in >> load ? load : std::nan("");
}

// "tcp://host:5555" -> "tcp://host:5557".
std::string ClockEndpoint(const std::string& ingest) {
  const auto colon = ingest.rfind(':');
  if (colon == std::string::npos) return "";
  try {
    return ingest.substr(0, colon + 1) + std::to_string(std::stoi(ingest.substr(colon + 1)) + 2);
  } catch (const std::exception&) {
    return "";
  }
}

}  // namespace

int Run(const NodeOptions& o, NodeSummary* summary_out) {
  NodeSummary summary;
  std::unique_ptr<JsonlWriter> writer;
  std::unique_ptr<AggregatorLink> link;
  zmq::context_t pub_context;
  std::unique_ptr<zmq::socket_t> pub;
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
    if (!o.output.empty() && o.output.rfind("jsonl:", 0) != 0) {
      throw util::ConfigError(o.output, "", "unknown output, expected jsonl:FILE (jsonl:- for standard output)");
    }
    source = OpenSource(o.source, o.source_options);
    if (!o.output.empty()) writer = std::make_unique<JsonlWriter>(o.output.substr(6));
    if (!o.aggregator.empty()) {
      LinkOptions lo;
      lo.endpoint = o.aggregator;
      lo.clock_endpoint = o.clock_endpoint.empty() ? ClockEndpoint(o.aggregator) : o.clock_endpoint;
      lo.node_id = o.node_id.empty() ? zone.name : o.node_id;
      link = std::make_unique<AggregatorLink>(lo);
    }
    pipe = std::make_unique<pipeline::ZonePipeline>(zone, layout, o.pipeline);
    if (!o.publish.empty()) {
      pub = std::make_unique<zmq::socket_t>(pub_context, zmq::socket_type::pub);
      pub->set(zmq::sockopt::linger, 0);
      pub->set(zmq::sockopt::sndhwm, 10);
      try {
        pub->bind(o.publish);
      } catch (const zmq::error_t& e) {
        throw util::ConfigError(o.publish, "", std::string("--publish: cannot bind: ") + e.what());
      }
    }
    BE_LOG_INFO("zone '{}' (calibration {}, {} {}x{}), source {}, mapping {}", zone.name, zone.calibration_id,
                geometry::ToString(zone.camera.model), zone.camera.width, zone.camera.height, source->Describe(),
                vision::ToString(o.pipeline.mapper.mode));
  } catch (const util::ConfigError& e) {
    std::fprintf(stderr, "birdseye-node: error: %s\n", e.what());
    return 2;
  }

  const auto start = std::chrono::steady_clock::now();
  auto last_log = start;
  const std::string node_id = o.node_id.empty() ? zone.name : o.node_id;
  // Status figures over the last interval.
  int64_t status_due_ns = 0, interval_start_ns = util::WallNs();
  uint64_t interval_frames = 0;
  double interval_latency_ms = 0, interval_detect_ms = 0, interval_map_ms = 0;
  int64_t pace_wall0 = 0, pace_frame0 = 0;
  bool ended = false;
  auto send_status = [&](int64_t now) {
    if (!link) return;
    messages::NodeStatus st;
    st.node_id = node_id;
    st.t_sent_ns = now;
    const double dt = (now - interval_start_ns) * 1e-9;
    st.fps = dt > 0 ? interval_frames / dt : 0;
    if (interval_frames) {
      st.capture_to_result_ms = interval_latency_ms / interval_frames;
      st.detect_ms = interval_detect_ms / interval_frames;
      st.map_ms = interval_map_ms / interval_frames;
    }
    st.frames = summary.frames;
    st.dropped_frames = source->dropped();
    st.dropped_messages = link->dropped();
    st.cpu_temperature_c = CpuTemperature();
    st.load_1m = LoadAverage();
    st.camera_state = ended ? messages::CameraState::kEnded : interval_frames ? messages::CameraState::kOk : messages::CameraState::kNoFrames;
    st.calibration_id = zone.calibration_id;
    st.calibration_residual_px = zone.residual_px;
    st.clock_offset_ns = link->clock_known() ? link->clock_offset_ns() : 0;
    st.clock_rtt_ms = link->clock_rtt_ms();
    link->SendStatus(st);
    interval_start_ns = now;
    interval_frames = 0;
    interval_latency_ms = interval_detect_ms = interval_map_ms = 0;
  };
  while (o.max_frames < 0 || static_cast<int64_t>(summary.frames) < o.max_frames) {
    SourceResult next = source->Next();
    if (next.status == SourceResult::Status::kEnd) break;
    if (next.status == SourceResult::Status::kBadFrame) {
      ++summary.bad_frames;
      BE_LOG_ERROR("{}; skipped", next.error);
      continue;
    }
    if (o.realtime && !source->live()) {
      // Pace at the frame times and stamp them on the wall clock, as a live camera would.
      if (pace_wall0 == 0) {
        pace_wall0 = util::WallNs();
        pace_frame0 = next.frame.t_capture_ns;
      }
      const int64_t due = pace_wall0 + (next.frame.t_capture_ns - pace_frame0);
      while (util::WallNs() < due) {
        if (link) link->Poll(util::WallNs());
        std::this_thread::sleep_for(std::chrono::microseconds(std::min<int64_t>(2000, std::max<int64_t>(1, (due - util::WallNs()) / 1000))));
      }
      next.frame.t_capture_ns = due;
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
    if (writer) writer->Write(FrameToJson(result, summary.frames));
    const int64_t now_ns = util::WallNs();
    if (link || pub) {
      messages::ZoneFrame f = FrameMessage(result, node_id, zone.camera.width, zone.camera.height);
      f.t_sent_ns = now_ns;
      if (link) {
        link->SendFrame(f);
        link->Poll(now_ns);
      }
      if (pub) {
        pub->send(zmq::buffer(std::string(wire::kTopicFrame)), zmq::send_flags::sndmore | zmq::send_flags::dontwait);
        pub->send(zmq::buffer(wire::Encode(f)), zmq::send_flags::dontwait);
      }
    }
    ++summary.frames;
    ++interval_frames;
    interval_latency_ms += (now_ns - next.frame.t_capture_ns) * 1e-6;
    interval_detect_ms += result.detect_ms;
    interval_map_ms += result.map_ms;
    summary.detections += result.robots.size();
    if (now_ns >= status_due_ns) {
      send_status(now_ns);
      status_due_ns = now_ns + 1'000'000'000;
    }
    const auto now = std::chrono::steady_clock::now();
    if (now - last_log > std::chrono::seconds(5)) {
      last_log = now;
      BE_LOG_INFO("{} frames, {} detections, {:.1f} fps{}", summary.frames, summary.detections,
                  summary.frames / std::chrono::duration<double>(now - start).count(),
                  link ? fmt::format(", {} sent, {} dropped, clock offset {:.2f} ms", link->sent(), link->dropped(),
                                     link->clock_offset_ns() * 1e-6)
                       : "");
    }
  }
  ended = true;
  if (link) {
    // Give the queue a moment to drain to a present aggregator, never long.
    send_status(util::WallNs());
    const int64_t until = util::WallNs() + 1'000'000'000;
    do {
      link->Poll(util::WallNs());
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    } while (util::WallNs() < until && link->sent() + link->dropped() < summary.frames + 1);
    summary.link_dropped = link->dropped();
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
