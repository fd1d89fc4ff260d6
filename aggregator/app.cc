#include "aggregator/app.h"

#include <chrono>
#include <cstdio>
#include <map>

#include <zmq.hpp>

#include "core/util/config_error.h"
#include "core/util/logging.h"
#include "core/util/rate_limiter.h"
#include "core/wire/foxglove.h"
#include "core/wire/schemas.h"
#include "core/wire/wire.h"
#include "core/util/clock.h"

namespace birdseye::aggregator {

bool AppOptions::Check(std::string* why) const {
  auto fail = [&](const std::string& s) {
    if (why) *why = s;
    return false;
  };
  if (field_path.empty()) return fail("--field is required");
  if (!(rate_hz > 0 && rate_hz <= 1000)) return fail("--rate must be within (0, 1000] Hz");
  if (!(segment_seconds > 0)) return fail("--segment-seconds must be positive");
  if (!core.Check()) return fail("aggregator options out of range");
  return true;
}

namespace {

}  // namespace

int RunAggregator(const AppOptions& o, std::atomic<bool>* stop, AppSummary* summary_out) {
  AppSummary summary;
  field::FieldLayout layout;
  std::string why;
  try {
    if (!o.Check(&why)) throw util::ConfigError("birdseye-aggregator", "", why);
    layout = field::LoadFieldLayout(o.field_path);
  } catch (const util::ConfigError& e) {
    std::fprintf(stderr, "birdseye-aggregator: error: %s\n", e.what());
    return 2;
  }
  zmq::context_t context(1);
  zmq::socket_t ingest(context, zmq::socket_type::pull);
  zmq::socket_t clock(context, zmq::socket_type::router);
  zmq::socket_t pub(context, zmq::socket_type::pub);
  for (auto* s : {&ingest, &clock, &pub}) s->set(zmq::sockopt::linger, 0);
  ingest.set(zmq::sockopt::rcvhwm, 10000);
  pub.set(zmq::sockopt::sndhwm, 1000);
  for (const auto& [socket, endpoint] : std::vector<std::pair<zmq::socket_t*, std::string>>{{&ingest, o.listen}, {&clock, o.clock}, {&pub, o.publish}}) {
    try {
      socket->bind(endpoint);
    } catch (const zmq::error_t& e) {
      std::fprintf(stderr, "birdseye-aggregator: error: %s: cannot bind: %s\n", endpoint.c_str(), e.what());
      return 2;
    }
  }
  std::unique_ptr<record::Recorder> recorder;
  std::map<std::string, int> channels;
  auto channel = [&](const std::string& topic, wire::SchemaId type) -> int {
    if (!recorder) return -1;
    auto it = channels.find(topic);
    if (it != channels.end()) return it->second;
    const auto s = wire::SchemaFor(type);
    return channels[topic] = recorder->AddChannel(topic, s.name, s.encoding, s.data);
  };
  if (!o.record_dir.empty()) {
    record::RecorderOptions ro;
    ro.dir = o.record_dir;
    ro.segment_seconds = o.segment_seconds;
    recorder = std::make_unique<record::Recorder>(ro);
    if (!recorder->Start(&why)) {
      std::fprintf(stderr, "birdseye-aggregator: error: %s\n", why.c_str());
      return 2;
    }
  }
  auto record = [&](const std::string& topic, wire::SchemaId type, int64_t t, const std::string& bytes) {
    const int c = channel(topic, type);
    if (c < 0) return;
    recorder->Write(c, t, t, bytes);
    ++summary.recorded;
  };
  auto publish = [&](const char* topic, const std::string& bytes) {
    pub.send(zmq::buffer(std::string(topic)), zmq::send_flags::sndmore | zmq::send_flags::dontwait);
    pub.send(zmq::buffer(bytes), zmq::send_flags::dontwait);
  };
  auto emit_events = [&](const std::vector<messages::Event>& events) {
    for (const auto& e : events) {
      BE_LOG_INFO("event {} {}: {}", messages::ToString(e.kind), e.subject, e.detail);
      const std::string bytes = wire::Encode(e);
      publish(wire::kTopicEvent, bytes);
      record(wire::kTopicEvent, wire::SchemaId::kEvent, e.t_ns, bytes);
    }
  };

  Aggregator agg(layout, o.core);
  util::RateLimiter malformed_log, clock_log(5'000'000'000);
  const int64_t period_ns = static_cast<int64_t>(1e9 / o.rate_hz);
  const int64_t start_ns = util::WallNs();
  int64_t next_tick = start_ns + period_ns, next_scene = start_ns, last_log = start_ns;
  BE_LOG_INFO("aggregator: ingest {}, publish {}, clock {}, {} Hz, recording to {}", o.listen, o.publish, o.clock, o.rate_hz,
              o.record_dir.empty() ? "(off)" : o.record_dir);
  zmq::pollitem_t items[] = {{ingest.handle(), 0, ZMQ_POLLIN, 0}, {clock.handle(), 0, ZMQ_POLLIN, 0}};
  while (!stop->load()) {
    int64_t now = util::WallNs();
    if (o.run_seconds > 0 && (now - start_ns) * 1e-9 >= o.run_seconds) break;
    const int64_t wait_ms = std::max<int64_t>(0, (next_tick - now) / 1'000'000);
    try {
      zmq::poll(items, 2, std::chrono::milliseconds(std::min<int64_t>(wait_ms, 100)));
    } catch (const zmq::error_t& e) {
      if (e.num() == EINTR) continue;  // a signal: the loop condition decides
      throw;
    }
    if (items[0].revents & ZMQ_POLLIN) {
      // Drain what is there, then tick if due.
      for (int k = 0; k < 1000; ++k) {
        std::vector<zmq::message_t> parts;
        zmq::message_t part;
        bool got = false;
        while (true) {
          const auto r = ingest.recv(part, zmq::recv_flags::dontwait);
          if (!r) break;
          got = true;
          const bool more = part.more();
          parts.push_back(std::move(part));
          if (!more) break;
        }
        if (!got) break;
        ++summary.messages;
        const int64_t t = util::WallNs();
        const std::string topic = parts.size() == 2 ? parts[0].to_string() : "";
        const std::string bytes = parts.size() == 2 ? parts[1].to_string() : "";
        bool ok = false;
        if (topic == wire::kTopicFrame) {
          if (const auto f = wire::DecodeZoneFrame(bytes, &why)) {
            ok = true;
            record(wire::kTopicFrame, wire::SchemaId::kZoneFrame, t, bytes);
            emit_events(agg.Feed(*f, t));
            // Low latency: the tracks this frame touched, right away, at the frame's capture time
            // (aggregator clock), so a robot gets its pose for a stated instant.
            messages::WorldState touched;
            touched.t_ns = agg.ToAggregatorTime(f->node_id, f->t_capture_ns);
            for (const auto& d : f->detections) {
              messages::Track track;
              if (!d.robot.empty() && agg.TrackAt(d.robot, touched.t_ns, &track)) touched.tracks.push_back(track);
            }
            if (!touched.tracks.empty()) {
              const std::string track_bytes = wire::Encode(touched);
              publish(wire::kTopicTrack, track_bytes);
              // Logged too: the ground truth at capture instants, which belief evaluation uses.
              record(wire::kTopicTrack, wire::SchemaId::kWorldState, touched.t_ns, track_bytes);
            }
          }
        } else if (topic == wire::kTopicBelief) {
          if (auto b = wire::DecodeBelief(bytes, &why)) {
            ok = true;
            ++summary.beliefs;
            b->t_received_ns = t;
            const std::string stamped = wire::Encode(*b);
            record(wire::kTopicBelief, wire::SchemaId::kBelief, t, stamped);
            publish(wire::kTopicBelief, stamped);  // viewers may draw beliefs beside the truth
          }
        } else if (topic == wire::kTopicStatus) {
          if (const auto s = wire::DecodeNodeStatus(bytes, &why)) {
            ok = true;
            record(wire::kTopicStatus, wire::SchemaId::kNodeStatus, t, bytes);
            publish(wire::kTopicStatus, bytes);  // for viewers' node panels
            agg.FeedStatus(*s, t);
            if (s->clock_offset_ns != 0) {
              agg.SetClockOffset(s->node_id, s->clock_offset_ns);
              if (std::abs(s->clock_offset_ns) * 1e-6 > o.clock_warn_ms && clock_log.Allow(t)) {
                BE_LOG_WARN("node {}: clock off by {:.1f} ms (over {} ms); capture times are corrected", s->node_id,
                            s->clock_offset_ns * 1e-6, o.clock_warn_ms);
              }
            }
          }
        } else {
          why = parts.size() != 2 ? "expected 2 message parts, got " + std::to_string(parts.size())
                                  : "unknown topic '" + topic.substr(0, 40) + "'";
        }
        if (!ok) {
          ++summary.malformed;
          if (malformed_log.Allow(t)) {
            BE_LOG_WARN("dropped a malformed message ({}); {} dropped so far", why, summary.malformed);
          }
        }
      }
    }
    if (items[1].revents & ZMQ_POLLIN) {
      for (int k = 0; k < 100; ++k) {
        zmq::message_t id, body;
        if (!clock.recv(id, zmq::recv_flags::dontwait)) break;
        if (!id.more() || !clock.recv(body, zmq::recv_flags::dontwait)) continue;
        const int64_t t2 = util::WallNs();
        auto ping = wire::DecodePing(body.to_string(), &why);
        if (!ping) {
          ++summary.malformed;
          continue;
        }
        ping->t2_aggregator_ns = t2;
        ping->t3_aggregator_ns = util::WallNs();
        clock.send(id, zmq::send_flags::sndmore | zmq::send_flags::dontwait);
        clock.send(zmq::buffer(wire::Encode(*ping)), zmq::send_flags::dontwait);
      }
    }
    now = util::WallNs();
    if (now >= next_tick) {
      std::vector<messages::Event> events;
      const messages::WorldState w = agg.Tick(now, &events);
      const std::string bytes = wire::Encode(w);
      publish(wire::kTopicWorld, bytes);
      ++summary.world_published;
      record(wire::kTopicWorld, wire::SchemaId::kWorldState, now, bytes);
      for (const auto& t : w.tracks) {
        record("/robots/" + t.robot + "/pose", wire::SchemaId::kPoseInFrame, now, wire::EncodePoseInFrame(t, now));
        record("/tf", wire::SchemaId::kFrameTransform, now, wire::EncodeFrameTransform(t, now));
      }
      if (now >= next_scene) {
        record("/map", wire::SchemaId::kSceneUpdate, now, wire::EncodeSceneUpdate(layout, w));
        next_scene = now + static_cast<int64_t>(1e9 / o.scene_rate_hz);
      }
      emit_events(events);
      next_tick += period_ns;
      if (next_tick < now) next_tick = now + period_ns;  // fell behind: skip, do not burst
    }
    if (now - last_log > 5'000'000'000) {
      last_log = now;
      const auto& s = agg.stats();
      BE_LOG_INFO("{} messages ({} malformed), {} detections ({} rejected, {} late), {} hand-overs, {} beliefs, {} recorded",
                  summary.messages, summary.malformed, s.detections, s.rejected, s.too_late, s.handovers, summary.beliefs,
                  summary.recorded);
    }
  }
  summary.core = agg.stats();
  if (recorder) {
    recorder->Close();
    summary.segments = recorder->segments();
  }
  BE_LOG_INFO("aggregator stopped: {} messages, {} malformed, {} world states, {} recorded", summary.messages,
              summary.malformed, summary.world_published, summary.recorded);
  if (summary_out) *summary_out = summary;
  return 0;
}

}  // namespace birdseye::aggregator
