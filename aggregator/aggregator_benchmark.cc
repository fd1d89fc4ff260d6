// Aggregator benchmarks (not tests):
//  1. throughput: 64 simulated node streams x 30 Hz x 10 tags, decoded from wire bytes and fused
//     -> detections per second of one core, and the CPU share the 64-stream load needs
//     (target: >= 60 k detections/s using < 25 % of one core);
//  2. added latency from a node's detection result (sent on loopback) to the aggregator's
//     publication of the fused track, p50 and p99 (target <= 2 ms p99).
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <thread>

#include <benchmark/benchmark.h>
#include <zmq.hpp>

#include "aggregator/aggregator.h"
#include "aggregator/app.h"
#include "aggregator/ingest_router.h"
#include "core/util/clock.h"
#include "core/util/logging.h"
#include "core/wire/wire.h"

namespace {

using namespace birdseye;

field::FieldLayout Layout(int robots) {
  field::FieldLayout f;
  for (int r = 0; r < robots; ++r) f.robots.push_back({"r" + std::to_string(r), 100 + r, 0.1, 0.1, 0, 0.09});
  return f;
}

// One second of traffic: 64 streams x 30 frames, each frame with 10 robot detections.
std::vector<std::string> Traffic() {
  std::vector<std::string> frames;
  for (int f = 0; f < 30; ++f) {
    for (int node = 0; node < 64; ++node) {
      messages::ZoneFrame z;
      z.node_id = "zone" + std::to_string(node);
      z.seq = f;
      z.t_capture_ns = f * 33'333'333;
      for (int k = 0; k < 10; ++k) {
        messages::Detection d;
        d.tag = 100 + (node * 10 + k) % 640;
        d.robot = "r" + std::to_string((node * 10 + k) % 640);
        d.x = 0.01 * f + k;
        d.y = node * 0.1;
        d.cov_xy = Eigen::Matrix2d::Identity() * 1e-6;
        d.yaw_var = 1e-4;
        z.detections.push_back(d);
      }
      frames.push_back(wire::Encode(z));
    }
  }
  return frames;
}

void BM_DecodeAndFuse(benchmark::State& state) {
  const auto traffic = Traffic();
  aggregator::Aggregator agg(Layout(640), {});
  size_t i = 0;
  int64_t detections = 0, second = 0;
  std::string why;
  for (auto _ : state) {
    const auto f = wire::DecodeZoneFrame(traffic[i], &why);
    auto frame = *f;
    frame.t_capture_ns += second * 1'000'000'000;  // keep time moving forward
    benchmark::DoNotOptimize(agg.Feed(frame, frame.t_capture_ns));
    detections += frame.detections.size();
    if (++i == traffic.size()) {
      i = 0;
      ++second;
    }
  }
  state.counters["detections_per_s"] = benchmark::Counter(static_cast<double>(detections), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_DecodeAndFuse)->MinTime(2.0);

// The same traffic through the ingest router (decode, record and publish sinks that drop the
// bytes, fuse, encode the touched tracks): the layer the live loop adds over BM_DecodeAndFuse.
void BM_RouterHandle(benchmark::State& state) {
  spdlog::set_level(spdlog::level::warn);  // the traffic's contact events would be logged at info
  auto traffic = Traffic();
  aggregator::IngestSinks sinks;
  size_t bytes_out = 0;
  sinks.record = [&](const std::string&, wire::SchemaId, int64_t, int64_t, const std::string& b) { bytes_out += b.size(); };
  sinks.publish = [&](const std::string&, const std::string& b) { bytes_out += b.size(); };
  aggregator::IngestRouter router(Layout(640), {}, {}, std::move(sinks));
  // Each second of traffic again, re-encoded with times one second on.
  size_t i = 0;
  int64_t detections = 0, second = 0;
  std::string why;
  for (auto _ : state) {
    if (i == 0 && second > 0) {
      state.PauseTiming();
      for (auto& t : traffic) {
        auto f = *wire::DecodeZoneFrame(t, &why);
        f.t_capture_ns += 1'000'000'000;
        t = wire::Encode(f);
      }
      state.ResumeTiming();
    }
    router.Handle(wire::kTopicFrame, traffic[i], second * 1'000'000'000 + static_cast<int64_t>(i / 64) * 33'333'333);
    detections += 10;
    if (++i == traffic.size()) {
      i = 0;
      ++second;
    }
  }
  benchmark::DoNotOptimize(bytes_out);
  spdlog::set_level(spdlog::level::info);
  state.counters["detections_per_s"] = benchmark::Counter(static_cast<double>(detections), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_RouterHandle)->MinTime(2.0);

void BM_Tick640Tracks(benchmark::State& state) {
  const auto traffic = Traffic();
  aggregator::Aggregator agg(Layout(640), {});
  std::string why;
  for (const auto& t : traffic) agg.Feed(*wire::DecodeZoneFrame(t, &why), 0);
  int64_t now = 1'000'000'000;
  for (auto _ : state) {
    std::vector<messages::Event> events;
    benchmark::DoNotOptimize(wire::Encode(agg.Tick(now += 33'333'333, &events)));
  }
}
BENCHMARK(BM_Tick640Tracks)->MinTime(1.0);

class Capture : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    for (const auto& r : runs) {
      if (r.run_type == Run::RT_Iteration && r.benchmark_name().rfind("BM_DecodeAndFuse", 0) == 0) {
        rate = r.counters.at("detections_per_s");
      }
      if (r.run_type == Run::RT_Iteration && r.benchmark_name().rfind("BM_RouterHandle", 0) == 0) {
        router_rate = r.counters.at("detections_per_s");
      }
    }
    ConsoleReporter::ReportRuns(runs);
  }
  double rate = 0, router_rate = 0;
};

void Latency() {
  std::atomic<bool> stop{false};
  aggregator::AppOptions o;
  const std::string field = "/tmp/birdseye_bench_field.yaml";
  field::SaveFieldLayout(field, Layout(10));
  o.field_path = field;
  o.listen = "tcp://127.0.0.1:29555";
  o.publish = "tcp://127.0.0.1:29556";
  o.clock = "tcp://127.0.0.1:29557";
  o.record_dir = "/tmp/birdseye_bench_rec";  // recording on, as in production
  std::thread agg([&] { aggregator::RunAggregator(o, &stop); });
  zmq::context_t ctx;
  zmq::socket_t push(ctx, zmq::socket_type::push), sub(ctx, zmq::socket_type::sub);
  push.set(zmq::sockopt::linger, 0);
  sub.set(zmq::sockopt::linger, 0);
  sub.set(zmq::sockopt::subscribe, wire::kTopicTrack);
  sub.set(zmq::sockopt::rcvtimeo, 200);
  push.connect(o.listen);
  sub.connect(o.publish);
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  std::vector<double> ms;
  for (int i = 0; i < 2000; ++i) {
    messages::ZoneFrame z;
    z.node_id = "zone1";
    z.seq = i;
    z.t_capture_ns = util::WallNs();
    for (int k = 0; k < 10; ++k) {
      messages::Detection d;
      d.tag = 100 + k;
      d.robot = "r" + std::to_string(k);
      d.x = 0.001 * i + k;
      d.cov_xy = Eigen::Matrix2d::Identity() * 1e-6;
      d.yaw_var = 1e-4;
      z.detections.push_back(d);
    }
    const std::string bytes = wire::Encode(z);
    const auto t0 = std::chrono::steady_clock::now();
    push.send(zmq::str_buffer("birdseye/frame"), zmq::send_flags::sndmore);
    push.send(zmq::buffer(bytes));
    zmq::message_t topic, body;
    if (sub.recv(topic) && sub.recv(body)) {
      if (i >= 100) ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(3));
  }
  stop = true;
  agg.join();
  std::sort(ms.begin(), ms.end());
  if (ms.empty()) {
    std::printf("latency: no replies\n");
    return;
  }
  std::printf("added latency node result -> fused track publication (loopback, %zu frames of 10 tags, recording on):\n"
              "  p50 %.3f ms, p99 %.3f ms, max %.3f ms (target p99 <= 2 ms)\n",
              ms.size(), ms[ms.size() / 2], ms[static_cast<size_t>(0.99 * (ms.size() - 1))], ms.back());
}

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  Capture reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  const double load = 64 * 30 * 10;
  if (reporter.rate > 0) {
    std::printf("\nthroughput: %.0f detections/s on one core (target >= 60000); the 64-stream load (%.0f/s) needs %.1f %% "
                "of one core, 60 k/s would need %.1f %% (target < 25 %%)\n",
                reporter.rate, load, 100 * load / reporter.rate, 100 * 60000 / reporter.rate);
  }
  if (reporter.router_rate > 0) {
    std::printf("through the ingest router (recording and publishing sinks that drop the bytes): %.0f detections/s\n",
                reporter.router_rate);
  }
  Latency();
  benchmark::Shutdown();
  return 0;
}
