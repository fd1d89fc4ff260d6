#include "aggregator/app.h"

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <stdexcept>

#include <spdlog/fmt/fmt.h>
#include <zmq.hpp>

#include "aggregator/access.h"
#include "aggregator/aggregator_flags.h"
#include "aggregator/metrics_server.h"
#include "core/record/recorder.h"
#include "core/util/clock.h"
#include "core/util/config_error.h"
#include "core/util/journal.h"
#include "core/util/logging.h"
#include "core/util/service.h"
#include "core/util/version.h"
#include "core/wire/wire.h"
#include "net/authorizer.h"
#include "net/security.h"

namespace birdseye::aggregator {

namespace {
// The recorder's options from the aggregator's flags (record_dir non-empty).
record::RecorderOptions RecorderOptionsOf(const AppOptions& o) {
  record::RecorderOptions ro;
  ro.dir = o.record_dir;
  ro.segment_seconds = o.segment_seconds;
  ro.segment_clock = record::SegmentClock::kMonotonic;  // segments by wall time, never by message stamps
  ro.keep = o.record_keep;
  ro.max_bytes = o.record_max_bytes;
  ro.buffer_bytes = o.record_buffer_bytes;
  ro.mcap.compression = o.compression;
  return ro;
}
// The aggregator's own field: --field, else the site's field.yaml (read once, at start: a
// changed site field reaches the nodes at once but the aggregator's fusion only on a restart).
std::string FieldPathOf(const AppOptions& o) {
  return o.field_path.empty() ? (std::filesystem::path(o.site.dir) / "field.yaml").string() : o.field_path;
}
}  // namespace

bool AppOptions::Check(std::string* why) const {
  auto fail = [why](const std::string& reason) { return util::Reject(why, reason); };
  if (field_path.empty() && site.dir.empty()) return fail("--field is required (or --site DIR, whose field.yaml is used)");
  if (!site.Check(why)) return false;
  if (listen.empty() || publish.empty() || clock.empty()) return fail("--listen, --publish and --clock must not be empty");
  if (!(rate_hz > 0 && rate_hz <= 1000)) return fail("--rate must be within (0, 1000] Hz");
  if (!(segment_seconds > 0)) return fail("--segment-seconds must be > 0 s");
  if (!metrics.empty() && !ParseMetricsEndpoint(metrics, why)) return false;
  if (!record_dir.empty() && !RecorderOptionsOf(*this).Check(why)) return false;
  if (secret_key.empty() != authorized.empty()) {
    return fail(secret_key.empty() ? "--authorized: given without --secret-key (give both or neither)"
                                   : "--secret-key: given without --authorized (the folder of the keys admitted)");
  }
  return router.Check(why) && core.Check(why);
}

std::string DescribeAppOptions(const AppOptions& o) {
  const std::string site_endpoint = o.site.endpoint.empty() ? DefaultSiteEndpoint(o.listen) : o.site.endpoint;
  return fmt::format(
      "birdseye-aggregator: field={} listen={} publish={} clock={} record={} rate={} segment-seconds={} compression={} "
      "keep={} max-bytes={} record-buffer={} seconds={} scene-rate={} clock-warn={} metrics={} site={} site-endpoint={} keys={} {} {}",
      FieldPathOf(o), o.listen, o.publish, o.clock, o.record_dir.empty() ? "(off)" : o.record_dir, o.rate_hz, o.segment_seconds,
      record::FlagName(o.compression), o.record_keep, o.record_max_bytes, o.record_buffer_bytes, o.run_seconds, o.router.scene_rate_hz,
      o.router.clock_warn_ms, o.metrics.empty() ? "(off)" : o.metrics, o.site.dir.empty() ? "(off)" : o.site.dir,
      o.site.dir.empty() ? "(off)" : site_endpoint, o.secret_key.empty() ? "(off: anyone may send)" : o.authorized,
      DescribeAggregatorOptions(o.core), DescribeLimits(o.router.limits));
}

int RunAggregator(const AppOptions& o, std::atomic<bool>* stop, AppSummary* summary_out) {
  field::FieldLayout layout;
  std::string why;
  if (!o.Check(&why)) {
    util::PrintError("birdseye-aggregator", why);
    return 2;
  }
  try {
    layout = field::LoadFieldLayout(FieldPathOf(o));
  } catch (const util::ConfigError& e) {
    util::PrintError("birdseye-aggregator", e.what());
    return 2;
  }
  const std::string version = util::VersionLine("birdseye-aggregator");
  BE_LOG_INFO("{}", version);
  BE_LOG_INFO("{}", DescribeAppOptions(o));
  zmq::context_t context(1);
  zmq::socket_t ingest(context, zmq::socket_type::pull);
  zmq::socket_t clock(context, zmq::socket_type::router);
  zmq::socket_t pub(context, zmq::socket_type::pub);
  for (auto* s : {&ingest, &clock, &pub}) s->set(zmq::sockopt::linger, 0);
  // CURVE on every bound socket with --secret-key; the ZAP handler starts before they bind.
  net::Curve curve;
  std::unique_ptr<net::Authorizer> authorizer;
  try {
    curve = net::LoadServerKey(o.secret_key);
    if (curve.on()) authorizer = std::make_unique<net::Authorizer>(&context, net::AuthorizerOptions{o.authorized});
  } catch (const util::ConfigError& e) {  // the key file
    util::PrintError("birdseye-aggregator", std::string("--secret-key: ") + e.what());
    return 2;
  } catch (const std::invalid_argument& e) {  // the --authorized folder
    util::PrintError("birdseye-aggregator", e.what());
    return 2;
  }
  if (!curve.on()) {
    BE_LOG_WARN("no --secret-key: CURVE is off; anyone who can reach {} and {} may send frames, statuses and beliefs, "
                "and anyone may subscribe to {} (docs/security.md)", o.listen, o.clock, o.publish);
  }
  net::Secure(&ingest, net::SocketKind::kIngest, curve);
  net::Secure(&clock, net::SocketKind::kClock, curve);
  net::Secure(&pub, net::SocketKind::kRequest, curve);  // PUB receives only subscriptions
  // Who sent a message: the ZAP User-Id, marked revoked when its key left --authorized since.
  auto sender_of = [&authorizer](const zmq::message_t& m) {
    Sender sender{net::UserIdOf(m)};
    if (authorizer && !sender.identity.empty() && !authorizer->Current(sender.identity, net::KeyOf(m))) sender = RevokedSender(sender.identity);
    return sender;
  };
  ingest.set(zmq::sockopt::rcvhwm, 10000);
  pub.set(zmq::sockopt::sndhwm, 1000);
  for (const auto& [socket, endpoint] : std::vector<std::pair<zmq::socket_t*, std::string>>{{&ingest, o.listen}, {&clock, o.clock}, {&pub, o.publish}}) {
    try {
      socket->bind(endpoint);
    } catch (const zmq::error_t& e) {
      util::PrintError("birdseye-aggregator", endpoint + ": cannot bind: " + e.what());
      return 2;
    }
  }
  std::unique_ptr<SiteServer> site;
  if (!o.site.dir.empty()) {
    try {
      SiteServerOptions site_options = o.site;
      site_options.curve = curve;
      site_options.sender_of = sender_of;
      site = std::make_unique<SiteServer>(&context, site_options, o.listen, util::WallNs());
    } catch (const util::ConfigError& e) {
      util::PrintError("birdseye-aggregator", e.what());
      return 2;
    }
  }
  std::unique_ptr<record::Recorder> recorder;
  std::unique_ptr<RecorderSink> recorder_sink;
  IngestSinks sinks;
  if (!o.record_dir.empty()) {
    record::RecorderOptions ro = RecorderOptionsOf(o);
    ro.mcap.library = version;
    recorder = std::make_unique<record::Recorder>(ro);
    if (!recorder->Start(&why)) {
      util::PrintError("birdseye-aggregator", why);
      return 2;
    }
    recorder_sink = std::make_unique<RecorderSink>(recorder.get());
    sinks.record = [&sink = *recorder_sink](const std::string& topic, wire::SchemaId schema, int64_t log_ns, int64_t pub_ns,
                                            const std::string& bytes) { sink(topic, schema, log_ns, pub_ns, bytes); };
  }
  sinks.publish = [&pub](const std::string& topic, const std::string& bytes) {
    pub.send(zmq::buffer(topic), zmq::send_flags::sndmore | zmq::send_flags::dontwait);
    pub.send(zmq::buffer(bytes), zmq::send_flags::dontwait);
  };
  IngestRouterOptions router_options = o.router;
  router_options.aggregator_version = version;
  IngestRouter router(layout, o.core, router_options, std::move(sinks));
  if (site) {
    BE_LOG_INFO("site: serving {} on {}", o.site.dir, site->endpoint());
    router.EmitEvents(site->initial_events());
  }
  util::ServiceNotifier notifier;
  int64_t service_status_due = 0;
  size_t tracks = 0, zones = 0;  // in the latest world state

  const int64_t start_ns = util::WallNs();
  // Metrics: the loop publishes a snapshot per tick; the server's threads render the latest.
  MetricsBoard metrics_board;
  RecordingTally recording_tally;
  std::unique_ptr<MetricsServer> metrics_server;
  auto publish_metrics = [&](messages::WorldState world, int64_t now_ns) {
    RecordingCounters recording =
        recorder ? recording_tally.Update(recorder->segments(), recorder->messages()) : RecordingCounters{};
    if (recorder) SetFaults(recorder->faults(), &recording);
    MetricsState state = MetricsStateOf(router, std::move(world), layout, recording, start_ns, now_ns);
    if (authorizer) state.auth_denied = authorizer->stats().denied;
    metrics_board.Publish(std::move(state));
  };
  if (!o.metrics.empty()) {
    MetricsServerOptions mo;
    mo.listen = o.metrics;
    metrics_server = MetricsServer::Start(mo, [&metrics_board] { return RenderMetrics(metrics_board.Latest()); }, &why);
    if (!metrics_server) {
      util::PrintError("birdseye-aggregator", why);
      return 2;
    }
    publish_metrics({}, start_ns);
    BE_LOG_INFO("metrics: GET /metrics on {} (port {})", o.metrics, metrics_server->port());
  }
  // Sockets bound, the recorder open, the metrics served: systemd may start the units that need us.
  notifier.Ready();
  notifier.Status("started: listening on " + o.listen);

  const int64_t period_ns = static_cast<int64_t>(1e9 / o.rate_hz);
  int64_t next_tick = start_ns + period_ns, last_log = start_ns;
  zmq::pollitem_t items[] = {{ingest.handle(), 0, ZMQ_POLLIN, 0}, {clock.handle(), 0, ZMQ_POLLIN, 0},
                             {site ? site->socket().handle() : nullptr, 0, ZMQ_POLLIN, 0}};
  while (!stop->load()) {
    int64_t now = util::WallNs();
    if (o.run_seconds > 0 && (now - start_ns) * 1e-9 >= o.run_seconds) break;
    // The poll loop feeds the watchdog: a hung loop stops the pings and systemd restarts us.
    notifier.Watchdog(util::MonotonicNs());
    const int64_t wait_ms = std::max<int64_t>(0, (next_tick - now) / 1'000'000);
    try {
      zmq::poll(items, site ? 3 : 2, std::chrono::milliseconds(std::min<int64_t>(wait_ms, 100)));
    } catch (const zmq::error_t& e) {
      if (e.num() == EINTR) continue;  // a signal: the loop condition decides
      throw;
    }
    if (items[0].revents & ZMQ_POLLIN) {
      // Drain what is there, then tick if due.
      for (int k = 0; k < 1000; ++k) {
        std::vector<zmq::message_t> parts;
        zmq::message_t part;
        while (ingest.recv(part, zmq::recv_flags::dontwait)) {
          const bool more = part.more();
          parts.push_back(std::move(part));
          if (!more) break;
        }
        if (parts.empty()) break;
        const int64_t t = util::WallNs();
        if (parts.size() == 2) {
          router.Handle(parts[0].to_string(), parts[1].to_string(), t, sender_of(parts[0]));
        } else {
          router.HandleMalformed("expected 2 message parts, got " + std::to_string(parts.size()), t);
        }
      }
    }
    if (items[1].revents & ZMQ_POLLIN) {
      for (int k = 0; k < 100; ++k) {
        zmq::message_t id, body;
        if (!clock.recv(id, zmq::recv_flags::dontwait)) break;
        if (!id.more() || !clock.recv(body, zmq::recv_flags::dontwait)) continue;
        const int64_t t2 = util::WallNs();
        const std::string bytes = body.to_string();
        const auto reply = router.HandlePing(bytes, t2, util::WallNs(), sender_of(body));
        if (!reply) continue;
        clock.send(id, zmq::send_flags::sndmore | zmq::send_flags::dontwait);
        clock.send(zmq::buffer(*reply), zmq::send_flags::dontwait);
      }
    }
    if (site) {
      if (items[2].revents & ZMQ_POLLIN) site->HandleRequests();
      router.EmitEvents(site->Tick(util::WallNs()));
    }
    now = util::WallNs();
    if (now >= next_tick) {
      messages::WorldState world = router.Tick(now);
      tracks = world.tracks.size();
      zones = world.zones.size();
      if (metrics_server) publish_metrics(std::move(world), now);
      next_tick += period_ns;
      if (next_tick < now) next_tick = now + period_ns;  // fell behind: skip, do not burst
    }
    if (notifier.enabled() && now >= service_status_due) {
      service_status_due = now + 1'000'000'000;
      const auto s = router.summary();
      notifier.Status(fmt::format("{} zones, {} robots, {} frames, {} messages ({} malformed), {} recorded{}", zones, tracks,
                                  s.frames, s.messages, s.malformed, s.recorded,
                                  recorder ? RecordingStatus(recorder->faults()) : ""));
    }
    if (now - last_log > 5'000'000'000) {
      last_log = now;
      const auto s = router.summary();
      BE_LOG_INFO("{} messages ({} malformed, {} refused), {} detections ({} rejected, {} late), {} hand-overs, {} beliefs, {} recorded",
                  s.messages, s.malformed, RefusedTotal(s), s.core.detections, s.core.rejected, s.core.too_late, s.core.handovers,
                  s.beliefs, s.recorded);
    }
  }
  notifier.Stopping();
  metrics_server.reset();  // stops serving before the state it reads goes away
  AppSummary summary;
  summary.ingest = router.summary();
  if (authorizer) summary.auth_denied = authorizer->stats().denied;
  if (recorder) {
    recorder->Close();
    summary.segments = recorder->segments();
    summary.recording_faults = recorder->faults();
  }
  BE_LOG_INFO("aggregator stopped: {} messages, {} malformed, {} world states, {} recorded", summary.ingest.messages,
              summary.ingest.malformed, summary.ingest.world_published, summary.ingest.recorded);
  if (authorizer) {
    std::string refused;
    for (const auto& [reason, n] : summary.ingest.refused) refused += fmt::format(" {}={}", reason, n);
    BE_LOG_INFO("authentication: {} handshakes denied; refused:{}", summary.auth_denied, refused.empty() ? " none" : refused);
  }
  if (summary_out) *summary_out = summary;
  return 0;
}

}  // namespace birdseye::aggregator
