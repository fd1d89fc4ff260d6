#include "node/node_run.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <future>
#include <memory>
#include <mutex>
#include <optional>
#include <thread>

#include <zmq.hpp>

#include "core/field/field_layout.h"
#include "core/util/clock.h"
#include "core/util/config_error.h"
#include "core/util/journal.h"
#include "core/util/logging.h"
#include "core/util/rate_limiter.h"
#include "core/util/service.h"
#include "core/util/version.h"
#include "core/vision/zone.h"
#include "core/wire/wire.h"
#include "node/aggregator_link.h"
#include "node/frame_message.h"
#include "node/jsonl_writer.h"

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

std::string OrNone(const std::string& s) { return s.empty() ? "(none)" : s; }

// The service side of a run: a heartbeat thread that feeds the watchdog while frames arrive
// (StallWatch), warns once when they stop, and ends a process whose loop cannot see a stop
// request because the source blocks. The loop reports frames through Frame().
class Heartbeat {
 public:
  Heartbeat(util::ServiceNotifier* notifier, const util::StallWatchOptions& options, std::string source)
      : notifier_(notifier), watch_(options), timeout_s_(options.stall_timeout_s), source_(std::move(source)) {
    watch_.Start(util::MonotonicNs());
    thread_ = std::thread([this] { Loop(); });
  }
  ~Heartbeat() {
    done_ = true;
    if (thread_.joinable()) thread_.join();
  }
  // The source is being reopened (camera: or gst: after an outage): the loop is alive and the
  // outage is handled and reported in NodeStatus, so the watchdog stays fed (the loop's thread).
  void Reopening() {
    const int64_t now = util::MonotonicNs();
    std::lock_guard<std::mutex> lock(mutex_);
    if (watch_.Frame(now)) BE_LOG_INFO("{}: being reopened; the watchdog is fed while it is", source_);
  }
  // A frame arrived (the loop's thread).
  void Frame() {
    const int64_t now = util::MonotonicNs();
    std::lock_guard<std::mutex> lock(mutex_);
    const int64_t silent = watch_.silent_ns(now);
    if (watch_.Frame(now)) BE_LOG_INFO("{}: frames again after {:.1f} s; the watchdog is fed again", source_, silent * 1e-9);
  }

 private:
  void Loop() {
    int64_t stop_seen_ns = 0;
    while (!done_) {
      const int64_t now = util::MonotonicNs();
      util::StallWatch::State state;
      int64_t silent;
      {
        std::lock_guard<std::mutex> lock(mutex_);
        state = watch_.Tick(now);
        silent = watch_.silent_ns(now);
      }
      if (state == util::StallWatch::State::kHealthy) {
        notifier_->Watchdog(now);
      } else if (state == util::StallWatch::State::kStalledNow) {
        BE_LOG_WARN("{}: no frame for {:.1f} s (--stall-timeout {} s): stalled; the systemd watchdog is no longer fed",
                    source_, silent * 1e-9, timeout_s_);
        notifier_->Status(fmt::format("stalled: no frame from {} for more than {} s", source_, timeout_s_));
      }
      if (util::StopRequested()) {
        if (stop_seen_ns == 0) stop_seen_ns = now;
        // The loop checks the flag after every frame; a source that blocks never lets it.
        if (now - stop_seen_ns > 2'000'000'000 && silent > 2'000'000'000) {
          BE_LOG_WARN("stop requested while {} delivers nothing: exiting without waiting for it", source_);
          notifier_->Stopping();
          std::fflush(nullptr);
          std::_Exit(0);
        }
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
  }
  util::ServiceNotifier* notifier_;
  std::mutex mutex_;
  util::StallWatch watch_;
  double timeout_s_;
  std::string source_;
  std::atomic<bool> done_{false};
  std::thread thread_;
};

// What the pipeline needs of a zone beyond LoadZone: --mapping homography needs the floor
// homography. Throws util::ConfigError naming zone_name (the file) and the field.
void RequirePipelineInputs(const vision::Zone& zone, const std::string& zone_name, const NodeOptions& o) {
  if (o.pipeline.mapper.mode == vision::MappingMode::kFloorHomography && !zone.polygon_from_image) {
    throw util::ConfigError(zone_name, "polygon_from_image",
                            "--mapping homography needs the floor homography (register with at least 4 floor tags)");
  }
}

// The site client of a node without --zone/--field, its cached revision (if any) in *config.
// A revision the aggregator serves later is accepted only when the pipeline can run it and its
// image size is the camera's (*frame_size, 0x0 before the first frame).
std::unique_ptr<SiteClient> StartSiteClient(const NodeOptions& o, const cv::Size* frame_size, std::optional<SiteConfig>* config) {
  auto site = std::make_unique<SiteClient>(MakeSiteClientOptions(o));
  site->SetAccept([&o, frame_size](const SiteConfig& c, std::string* why) {
    try {
      RequirePipelineInputs(c.zone, "site zones/" + o.node_id + ".yaml", o);
    } catch (const util::ConfigError& e) {
      *why = e.what();
      return false;
    }
    if (frame_size->area() > 0 && (frame_size->width != c.zone.camera.width || frame_size->height != c.zone.camera.height)) {
      *why = fmt::format("site zones/{}.yaml: camera.image_width, camera.image_height: the zone is calibrated for {}x{} but the camera's frames are {}x{}",
                         o.node_id, c.zone.camera.width, c.zone.camera.height, frame_size->width, frame_size->height);
      return false;
    }
    return true;
  });
  std::string why;
  *config = site->LoadCache(&why);
  if (*config) {
    try {
      RequirePipelineInputs((*config)->zone, (*config)->zone_path, o);
    } catch (const util::ConfigError& e) {
      why = e.what();
      config->reset();
    }
  }
  if (*config) {
    BE_LOG_INFO("site: starting from the cached revision {} ({}) until {} confirms or replaces it", (*config)->revision,
                (*config)->zone_path, MakeSiteClientOptions(o).endpoint);
  } else {
    BE_LOG_WARN("site: {}; camera-only until {} serves zones/{}.yaml", why, MakeSiteClientOptions(o).endpoint, o.node_id);
  }
  return site;
}

// Swaps the pipeline to a site revision (between frames).

}  // namespace

bool NodeOptions::Check(std::string* why) const {
  auto fail = [why](const std::string& reason) { return util::Reject(why, reason); };
  if (zone_path.empty() != field_path.empty()) {
    return fail(zone_path.empty() ? "--zone: expected a zone file with --field (or neither, to fetch both from the aggregator's site), got none"
                                  : "--field: expected a field layout file with --zone (or neither, to fetch both from the aggregator's site), got none");
  }
  if (!keys.Check(why)) return false;  // --secret-key, --aggregator-key (before the link options load them)
  if (UsesSite(*this)) {
    if (node_id.empty()) return fail("--node-id: expected this node's name (the site's zones/<node-id>.yaml) without --zone, got none");
    if (!MakeSiteClientOptions(*this).Check(why)) return false;  // --site-endpoint, --cache-dir, --site-poll
  } else if (!(site_poll_s >= 0.05 && site_poll_s <= 3600)) {
    return fail("--site-poll: expected 0.05..3600 s, got " + util::FormatNumber(site_poll_s));
  }
  if (zone_path.empty() && !UsesSite(*this) && !CameraOnly(*this)) {
    return fail("--zone: expected a zone file (birdseye-calib zone), or --aggregator and --node-id to fetch it from the aggregator's "
                "site, or --serve alone to serve the camera only, got none");
  }
  if (source.empty()) return fail("--source: expected images:DIR, video:PATH, camera:DEVICE, gst:PIPELINE or sim:SCENE, got none");
  if (!output.empty() && (output.rfind("jsonl:", 0) != 0 || output.size() == 6)) {
    return fail("--output: expected jsonl:FILE (jsonl:- for standard output) or nothing, got '" + output + "'");
  }
  if (!JsonlWriterOptions{output.empty() ? "" : output.substr(6), output_max_bytes, output_keep}.Check(why)) return false;
  if (max_frames < -1) return fail("--max-frames: expected -1 (all) or a count >= 0, got " + std::to_string(max_frames));
  if (!pipeline.Check(why)) return false;  // --decimate, --threads, --blur, --max-hamming, --min-margin, --corner-sigma
  if (!source_options.Check(why)) return false;
  if (!stall.Check(why)) return false;  // --stall-timeout
  if (!drift.Check(why)) return false;  // --drift-*, --moved-threshold
  if (!serve.Check(why)) return false;  // --serve, --preview-fps, --preview-width
  // The link's ranges are checked even without --aggregator, so that a bad value never waits
  // for the day an aggregator is given.
  LinkOptions link = MakeLinkOptions(*this, "node");
  if (link.endpoint.empty()) link.endpoint = "tcp://unused:1";
  return link.Check(why);
}

namespace {

// A file's text, "" when it cannot be read (the camera server's zone answer).
std::string ReadText(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

}  // namespace

bool CameraOnly(const NodeOptions& o) {
  return !o.serve.endpoint.empty() && o.zone_path.empty() && o.field_path.empty() && o.aggregator.empty();
}

LinkOptions MakeLinkOptions(const NodeOptions& o, const std::string& zone_name) {
  LinkOptions lo;
  lo.endpoint = o.aggregator;
  lo.clock_endpoint = o.clock_endpoint.empty() ? DefaultClockEndpoint(o.aggregator) : o.clock_endpoint;
  lo.node_id = o.node_id.empty() ? zone_name : o.node_id;
  lo.queue_limit = o.queue_limit;
  lo.ping_period_s = o.ping_period_s;
  lo.clock.window = o.clock_window;
  lo.curve = o.keys.Load();  // Check() has loaded the files once already
  lo.clock.best_fraction = o.clock_best;
  return lo;
}

bool UsesSite(const NodeOptions& o) { return o.zone_path.empty() && o.field_path.empty() && !o.aggregator.empty(); }

SiteClientOptions MakeSiteClientOptions(const NodeOptions& o) {
  SiteClientOptions so;
  so.endpoint = o.site_endpoint.empty() ? DefaultSiteEndpoint(o.aggregator) : o.site_endpoint;
  so.node_id = o.node_id;
  so.cache_dir = o.cache_dir.empty() ? DefaultCacheDir(o.node_id) : o.cache_dir;
  so.poll_s = o.site_poll_s;
  so.curve = o.keys.Load();
  return so;
}

bool IsLiveSourceSpec(const std::string& spec) { return spec.rfind("camera:", 0) == 0 || spec.rfind("gst:", 0) == 0; }

std::string DefaultClockEndpoint(const std::string& ingest) { return EndpointWithPortOffset(ingest, 2); }

std::string ToString(const NodeOptions& o) {
  const auto& d = o.pipeline.detector;
  return fmt::format(
      "zone={} field={} site-endpoint={} cache-dir={} site-poll={}s source={} output={} output-max-bytes={} output-keep={} max-frames={} aggregator={} clock-endpoint={} node-id={} publish={} "
      "realtime={} queue-limit={} ping-period={}s clock-window={} clock-best={} mapping={} decimate={} threads={} blur={}px max-hamming={} "
      "min-margin={} refine={} corner-sigma={}px file-fps={}Hz stall-timeout={}s",
      OrNone(o.zone_path), OrNone(o.field_path), OrNone(o.site_endpoint), OrNone(o.cache_dir), o.site_poll_s, o.source, OrNone(o.output), o.output_max_bytes, o.output_keep, o.max_frames, OrNone(o.aggregator),
      OrNone(o.clock_endpoint), OrNone(o.node_id), OrNone(o.publish), o.realtime, o.queue_limit, o.ping_period_s, o.clock_window, o.clock_best,
      vision::ToString(o.pipeline.mapper.mode), d.decimate, d.threads, d.blur_sigma, d.max_hamming,
      d.min_decision_margin, o.pipeline.refiner.enabled, o.pipeline.mapper.corner_sigma_px, o.source_options.file_fps,
      o.stall.stall_timeout_s) + " " + ToString(o.drift) +
         fmt::format(" readout-time={} exposure-time={}s",
                     o.pipeline.timing.readout_time_s < 0 ? std::string("zone") : fmt::format("{}s", o.pipeline.timing.readout_time_s),
                     o.pipeline.timing.exposure_time_s);
}

int Run(const NodeOptions& o, NodeSummary* summary_out) {
  NodeSummary summary;
  std::unique_ptr<JsonlWriter> writer;
  std::unique_ptr<AggregatorLink> link;
  zmq::context_t pub_context;
  std::unique_ptr<zmq::socket_t> pub;
  std::unique_ptr<FrameSource> source;
  std::unique_ptr<pipeline::ZonePipeline> pipe;
  std::unique_ptr<DriftMonitor> drift;
  uint64_t reregistrations = 0;
  field::FieldLayout layout;
  std::unique_ptr<CameraServer> server;
  vision::Zone zone;
  std::string why;
  if (!o.Check(&why)) {
    util::PrintError("birdseye-node", why);
    return 2;
  }
  NodeOptions effective = o;
  std::unique_ptr<SiteClient> site;
  cv::Size frame_size;  // the camera's, from the latest frame
  // The zone and layout the node runs with, its pipeline and drift check, from the files or a
  // site revision (from: "site revision R" for the log; "" files).
  // The camera server (--serve) answers zone requests with the site files in use.
  std::string site_zone_file, site_field_file;
  auto install = [&](const vision::Zone& z, const field::FieldLayout& l, const std::string& from) {
    zone = z;
    layout = l;
    pipe = std::make_unique<pipeline::ZonePipeline>(zone, layout, o.pipeline);
    drift = std::make_unique<DriftMonitor>(zone, layout, WithRefiner(o.drift, o.pipeline.refiner));
    if (server && !site_zone_file.empty()) server->SetZone(ReadText(site_zone_file), ReadText(site_field_file));
    if (!from.empty()) {
      BE_LOG_INFO("zone '{}' (calibration {}, {} {}x{}) from {}", zone.name, zone.calibration_id,
                  geometry::ToString(zone.camera.model), zone.camera.width, zone.camera.height, from);
    }
  };
  const bool camera_only = CameraOnly(o);
  try {
    // Camera-only: no zone, so no pipeline; the node goes by --node-id or the host's name.
    if (camera_only) zone.name = o.node_id.empty() ? HostName() : o.node_id;
    if (UsesSite(o)) {
      std::optional<SiteConfig> cached;
      site = StartSiteClient(o, &frame_size, &cached);
      effective.site_endpoint = MakeSiteClientOptions(o).endpoint;
      effective.cache_dir = MakeSiteClientOptions(o).cache_dir;
      if (cached) {
        site_zone_file = cached->zone_path;
        site_field_file = cached->field_path;
        install(cached->zone, cached->layout, "site revision " + cached->revision);
      }
    } else if (!camera_only) {
      const vision::Zone file_zone = vision::LoadZone(o.zone_path);
      RequirePipelineInputs(file_zone, o.zone_path, o);
      install(file_zone, field::LoadFieldLayout(o.field_path), "");
    }
    source = OpenSource(o.source, o.source_options);
    if (!o.output.empty()) {
      writer = std::make_unique<JsonlWriter>(JsonlWriterOptions{o.output.substr(6), o.output_max_bytes, o.output_keep});
    }
    const LinkOptions lo = MakeLinkOptions(o, zone.name);
    effective.node_id = lo.node_id;
    if (!o.aggregator.empty()) {
      effective.clock_endpoint = lo.clock_endpoint;
      link = std::make_unique<AggregatorLink>(lo);
    }
    if (!o.serve.endpoint.empty()) {
      CameraServerOptions serve = o.serve;
      serve.node_id = effective.node_id;
      serve.detector = o.pipeline.detector;
      server = StartCameraServer(serve, UsesSite(o) ? "" : o.zone_path, UsesSite(o) ? "" : o.field_path);
      if (pipe && !site_zone_file.empty()) server->SetZone(ReadText(site_zone_file), ReadText(site_field_file));
    }
    if (!o.publish.empty()) {
      pub = std::make_unique<zmq::socket_t>(pub_context, zmq::socket_type::pub);
      pub->set(zmq::sockopt::linger, 0);
      pub->set(zmq::sockopt::sndhwm, 10);
      net::Secure(pub.get(), net::SocketKind::kRequest);  // receives only subscriptions
      try {
        pub->bind(o.publish);
      } catch (const zmq::error_t& e) {
        throw util::ConfigError(o.publish, "", std::string("--publish: cannot bind: ") + e.what());
      }
    }
    BE_LOG_INFO("birdseye-node: {}", ToString(effective));
    if (camera_only) BE_LOG_INFO("camera-only: no --zone/--field, so no pipeline and no zone frames; source {}", source->Describe());
    if (!site && !camera_only) {
      BE_LOG_INFO("zone '{}' (calibration {}, {} {}x{}), source {}, mapping {}", zone.name, zone.calibration_id,
                  geometry::ToString(zone.camera.model), zone.camera.width, zone.camera.height, source->Describe(),
                  vision::ToString(o.pipeline.mapper.mode));
    }
  } catch (const std::exception& e) {
    // Configuration and input errors name their file and field; any other start-up failure
    // (a device, a socket) is just as fatal.
    util::PrintError("birdseye-node", e.what());
    return 2;
  }

  util::ServiceNotifier notifier;
  const std::string version = util::VersionLine("birdseye-node");
  BE_LOG_INFO("{}", version);
  notifier.Ready();
  notifier.Status("started: " + source->Describe());
  // After READY=1, so that no ping comes first. Also outside systemd: the stall warning, and
  // the way out of a source that blocks on Ctrl-C.
  auto heartbeat = std::make_unique<Heartbeat>(&notifier, o.stall, source->Describe());
  int64_t service_status_due_ns = 0;
  size_t robots_in_view = 0;

  const auto start = std::chrono::steady_clock::now();
  auto last_log = start;
  const std::string node_id = effective.node_id;
  // Status figures over the last interval.
  int64_t status_due_ns = 0, interval_start_ns = util::WallNs();
  uint64_t interval_frames = 0;
  double interval_latency_ms = 0, interval_detect_ms = 0, interval_map_ms = 0;
  int64_t pace_wall0 = 0, pace_frame0 = 0;
  bool ended = false;
  uint64_t zone_frames_sent = 0;  // zone frames handed to the link (none without a pipeline)
  bool live_source_ended = false;  // camera:/gst: ended: a failure, so that systemd restarts the node
  // Unreadable frames: the first logged, then at most one line per 10 s with the count since.
  util::RateLimiter bad_frame_log(10'000'000'000);
  auto bad_frame = [&](const std::string& what) {
    ++summary.bad_frames;
    const uint64_t since = bad_frame_log.suppressed();
    if (bad_frame_log.Allow(util::MonotonicNs())) {
      BE_LOG_ERROR("{}; skipped{}", what, since ? fmt::format(" ({} more unreadable frames skipped since the last report)", since) : "");
    }
  };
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
    const SourceHealth health = source->health();
    st.camera_state = ended ? messages::CameraState::kEnded
                      : health.reopening ? messages::CameraState::kReopening
                      : interval_frames  ? messages::CameraState::kOk
                                         : messages::CameraState::kNoFrames;
    st.source_reopens = health.reopens;
    st.source_error = health.error;
    st.calibration_id = zone.calibration_id;
    st.calibration_residual_px = zone.residual_px;
    st.floor_sigma_mm = zone.floor_sigma_mm;              // from the zone file (0: unknown)
    st.floor_sigma_worst_mm = zone.floor_sigma_worst_mm;
    st.clock_offset_ns = link->clock_known() ? link->clock_offset_ns() : 0;
    st.clock_rtt_ms = link->clock_rtt_ms();
    st.version = version;
    st.uptime_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    st.config_source = site ? site->source() : "files";
    st.config_error = site ? site->error() : "";
    st.site_revision = site ? site->revision() : "";
    if (drift) FillDrift(drift->report(), reregistrations, &st);
    st.reregistrations = reregistrations;  // also while no zone runs (a refused site revision)
    st.bad_frames = summary.bad_frames;
    if (server) st.serve_endpoint = AdvertisedEndpoint(server->endpoint(), HostName());
    link->SendStatus(st);
    interval_start_ns = now;
    interval_frames = 0;
    interval_latency_ms = interval_detect_ms = interval_map_ms = 0;
  };
  while ((o.max_frames < 0 || static_cast<int64_t>(summary.frames) < o.max_frames) && !util::StopRequested()) {
    if (site) {
      if (auto config = site->Poll(util::WallNs())) {
        site_zone_file = config->zone_path;
        site_field_file = config->field_path;
        install(config->zone, config->layout, "site revision " + config->revision);
      }
    }
    SourceResult next = source->Next();
    if (next.status == SourceResult::Status::kEnd) {
      if (IsLiveSourceSpec(o.source) && !util::StopRequested()) {
        live_source_ended = true;
        BE_LOG_ERROR("{}: source ended{}; exit status 4, so that systemd (Restart=on-failure) starts the node again",
                     source->Describe(), next.error.empty() ? "" : ": " + next.error);
      } else if (!next.error.empty()) {
        BE_LOG_WARN("{}: {}", source->Describe(), next.error);
      }
      break;
    }
    if (next.status == SourceResult::Status::kIdle) {
      // A live source without a frame (a camera being reopened): keep the link and status going.
      const int64_t idle_ns = util::WallNs();
      if (source->health().reopening) heartbeat->Reopening();
      if (link) link->Poll(idle_ns);
      if (idle_ns >= status_due_ns) {
        send_status(idle_ns);
        status_due_ns = idle_ns + 1'000'000'000;
      }
      continue;
    }
    if (next.status == SourceResult::Status::kBadFrame) {
      bad_frame(next.error);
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
    heartbeat->Frame();
    frame_size = next.frame.gray.size();
    if (!pipe) {
      // No pipeline (camera-only, or the site has no zone for this node yet): the frame is only served.
      if (server) server->Offer(next.frame, nullptr);
      ++summary.frames;
      ++interval_frames;
      const int64_t now_ns = util::WallNs();
      if (link) link->Poll(now_ns);
      if (notifier.enabled() && now_ns >= service_status_due_ns) {
        service_status_due_ns = now_ns + 1'000'000'000;
        notifier.Status(fmt::format("no zone ({}): {} frames{}", site ? "waiting for the site's" : "camera-only", summary.frames,
                                    server ? ", serving the camera" : ""));
      }
      if (now_ns >= status_due_ns) {
        send_status(now_ns);
        status_due_ns = now_ns + 1'000'000'000;
      }
      continue;
    }
    pipeline::FeedError error;
    const auto result = pipe->Feed(next.frame, &error);
    if (error == pipeline::FeedError::kSizeMismatch && site) {
      site->Refuse(site->revision(), fmt::format("site zones/{}.yaml: camera.image_width, camera.image_height: the zone is calibrated for {}x{} but the camera's frames are {}x{}",
                                                 o.node_id, zone.camera.width, zone.camera.height, frame_size.width, frame_size.height));
      pipe.reset();
      drift.reset();
      zone = vision::Zone{};
      if (server) server->SetZone("", "");  // the refused zone is not the node's
      site_zone_file.clear();
      site_field_file.clear();
      continue;
    }
    if (error == pipeline::FeedError::kSizeMismatch) {
      util::PrintError("birdseye-node",
                       fmt::format("{}: camera.image_width, camera.image_height: the zone is calibrated for {}x{} but frame "
                                   "'{}' from {} is {}x{}",
                                   o.zone_path, zone.camera.width, zone.camera.height, next.frame.source, source->Describe(),
                                   next.frame.gray.cols, next.frame.gray.rows));
      return 2;
    }
    if (error != pipeline::FeedError::kNone) {
      bad_frame(fmt::format("frame '{}': {}", next.frame.source, pipeline::ToString(error)));
      continue;
    }
    if (drift && drift->Feed(next.frame.gray, result.known_detections, next.frame.t_capture_ns) && drift->ShouldReregister()) {
      // --auto-reregister: the new pose holds from the next frame on; the file is not rewritten.
      std::string refused;
      if (const auto adopted = drift->Reregistered(&refused)) {
        BE_LOG_WARN("camera moved: floor drift {:.2f} mm over {} tags; adopted the live pose (calibration {} -> {}); {} is not rewritten",
                    drift->report().drift_floor_mm, drift->report().tags, zone.calibration_id, adopted->calibration_id, site ? site_zone_file : o.zone_path);
        zone = *adopted;
        pipe = std::make_unique<pipeline::ZonePipeline>(zone, layout, o.pipeline);
        drift->Reset(zone);
        ++reregistrations;
      } else {
        BE_LOG_DEBUG("camera moved, live pose not adopted: {}", refused);
      }
    }
    if (server) server->Offer(next.frame, &result);
    if (writer) writer->Write(FrameToJson(result, summary.frames));
    const int64_t now_ns = util::WallNs();
    if (link || pub) {
      messages::ZoneFrame f = FrameMessage(result, node_id, zone.camera.width, zone.camera.height);
      f.t_sent_ns = now_ns;
      if (link) {
        ++zone_frames_sent;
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
    robots_in_view = result.robots.size();
    if (notifier.enabled() && now_ns >= service_status_due_ns) {
      service_status_due_ns = now_ns + 1'000'000'000;
      const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      notifier.Status(fmt::format("{:.1f} fps, {} frames, {} robots in view{}", seconds > 0 ? summary.frames / seconds : 0.0,
                                  summary.frames, robots_in_view,
                                  link ? fmt::format(", {} sent, {} dropped", link->sent(), link->dropped()) : ""));
    }
    if (now_ns >= status_due_ns) {
      send_status(now_ns);
      status_due_ns = now_ns + 1'000'000'000;
    }
    const auto now = std::chrono::steady_clock::now();
    if (now - last_log > std::chrono::seconds(5)) {
      last_log = now;
      BE_LOG_INFO("{} frames, {} detections, {:.1f} fps{}", summary.frames, summary.detections,
                  summary.frames / std::chrono::duration<double>(now - start).count(),
                  link ? fmt::format(", {} sent, {} dropped, clock offset {:.2f} ms (rtt {:.2f} ms, jitter {:.2f} ms){}",
                                     link->sent(), link->dropped(), link->clock_offset_ns() * 1e-6, link->clock_rtt_ms(),
                                     link->clock_jitter_ms(), link->clock_known() ? "" : " unknown")
                       : "");
    }
  }
  ended = true;
  notifier.Stopping();
  heartbeat.reset();
  if (util::StopRequested()) BE_LOG_INFO("stop requested: shutting down");
  if (link) {
    // Give the queue a moment to drain to a present aggregator, never long.
    send_status(util::WallNs());
    const int64_t until = util::WallNs() + 1'000'000'000;
    do {
      link->Poll(util::WallNs());
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    } while (util::WallNs() < until && link->sent() + link->dropped() < zone_frames_sent + 1);
    summary.link_dropped = link->dropped();
  }
  summary.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  summary.dropped = source->dropped();
  BE_LOG_INFO("done: {} frames, {} robot detections, {} unreadable, {} dropped, {:.1f} fps", summary.frames,
              summary.detections, summary.bad_frames, summary.dropped,
              summary.seconds > 0 ? summary.frames / summary.seconds : 0.0);
  if (summary_out) *summary_out = summary;
  // A stop asked for is a success; a live source that ended is not (4), nor unreadable input (3).
  const int status = util::StopRequested() ? 0 : live_source_ended ? 4 : summary.bad_frames == 0 ? 0 : 3;
  if (util::StopRequested()) {
    // A live source blocked in a read that nothing interrupts (a FIFO without a writer, a hung
    // driver) may never close; the results are written, so do not wait for it longer than 3 s.
    auto closing = std::async(std::launch::async, [s = std::move(source)]() mutable { s.reset(); });
    if (closing.wait_for(std::chrono::seconds(3)) != std::future_status::ready) {
      BE_LOG_WARN("the source did not close within 3 s of the stop request: exiting without waiting for it");
      std::fflush(nullptr);
      std::_Exit(status);
    }
  }
  return status;
}

}  // namespace birdseye::node
