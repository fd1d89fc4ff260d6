// Recording benchmarks (not tests): the cost and the gain of chunk compression. Re-writes the
// messages of a recording (argument: an MCAP segment or a folder of them, e.g. the demo's
// out/log; without one, 60 s of synthetic 30 Hz world-state-like messages) with each
// --compression, and reports
//  - write: MB/s of uncompressed message records through McapWriter (compression included),
//  - read: MB/s of ReadMcap on the result (decompression included),
//  - bytes: the file's size, and bytes_per_hour scaled by the recording's log-time span.
//   build/core/record/record_benchmark demo_out/log
#include <cstdio>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>

#include "core/record/log_reader.h"
#include "core/record/mcap.h"
#include "core/util/logging.h"

namespace {

using namespace birdseye;

struct Input {
  struct Channel {
    std::string topic, schema_name, schema_encoding, schema_data, message_encoding;
  };
  std::vector<Channel> channels;
  std::vector<std::pair<size_t, record::McapMessage>> messages;  // channel index, message
  uint64_t record_bytes = 0;                                     // message records, uncompressed
  double span_s = 0;                                             // log time, first to last
};

Input g_input;

void Load(const std::string& path) {
  std::map<std::string, size_t> by_topic;
  uint64_t first = UINT64_MAX, last = 0;
  for (const auto& segment : record::Segments(path)) {
    auto c = record::ReadMcap(segment);
    for (auto& m : c.messages) {
      const auto& ch = c.channels.at(m.channel_id);
      auto [it, added] = by_topic.emplace(ch.topic, g_input.channels.size());
      if (added) {
        const auto s = c.schemas.count(ch.schema_id) ? c.schemas.at(ch.schema_id) : record::McapSchemaInfo{};
        g_input.channels.push_back({ch.topic, s.name, s.encoding, s.data, ch.message_encoding});
      }
      first = std::min(first, m.log_time_ns);
      last = std::max(last, m.log_time_ns);
      g_input.record_bytes += 31 + m.data.size();
      g_input.messages.emplace_back(it->second, std::move(m));
    }
  }
  g_input.span_s = last > first ? (last - first) * 1e-9 : 0;
}

// 60 s at 30 Hz of a 200-byte message whose numbers change a little each tick, as world states do.
void Synthesize() {
  g_input.channels.push_back({"birdseye/world", "synthetic", "protobuf", "", "protobuf"});
  for (int i = 0; i < 1800; ++i) {
    std::string data;
    for (int k = 0; k < 25; ++k) {
      const uint64_t v = 1'000'000ull * k + static_cast<uint64_t>(i) * (k + 1) * 37;
      data.append(reinterpret_cast<const char*>(&v), 8);
    }
    record::McapMessage m{0, 0, 1'700'000'000'000'000'000ull + i * 33'333'333ull, 0, data};
    g_input.record_bytes += 31 + data.size();
    g_input.messages.emplace_back(0, std::move(m));
  }
  g_input.span_s = 1799 / 30.0;
}

std::string Write(record::Compression compression) {
  const std::string path =
      (std::filesystem::temp_directory_path() / ("record_benchmark_" + record::FlagName(compression) + ".mcap")).string();
  record::McapWriterOptions o;
  o.compression = compression;
  record::McapWriter w(o);
  std::string why;
  if (!w.Open(path, &why)) {
    std::fprintf(stderr, "%s\n", why.c_str());
    std::exit(1);
  }
  std::vector<uint16_t> ids;
  for (const auto& c : g_input.channels) ids.push_back(w.AddChannel(w.AddSchema(c.schema_name, c.schema_encoding, c.schema_data), c.topic, c.message_encoding));
  for (const auto& [ch, m] : g_input.messages) w.Write(ids[ch], m.log_time_ns, m.publish_time_ns, m.data);
  w.Close();
  return path;
}

void BM_Write(benchmark::State& state) {
  const auto compression = static_cast<record::Compression>(state.range(0));
  std::string path;
  for (auto _ : state) path = Write(compression);
  const auto bytes = std::filesystem::file_size(path);
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations() * g_input.record_bytes));
  state.counters["bytes"] = static_cast<double>(bytes);
  state.counters["ratio"] = static_cast<double>(g_input.record_bytes) / static_cast<double>(bytes);
  if (g_input.span_s > 0) state.counters["MB_per_hour"] = bytes / g_input.span_s * 3600 / 1e6;
  state.SetLabel(record::FlagName(compression));
}

void BM_Read(benchmark::State& state) {
  const auto compression = static_cast<record::Compression>(state.range(0));
  const std::string path = Write(compression);
  size_t n = 0;
  for (auto _ : state) n = record::ReadMcap(path).messages.size();
  if (n != g_input.messages.size()) state.SkipWithError("read back another message count");
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations() * g_input.record_bytes));
  state.SetLabel(record::FlagName(compression));
}

constexpr int kNone = static_cast<int>(record::Compression::kNone);
constexpr int kLz4 = static_cast<int>(record::Compression::kLz4);
constexpr int kZstd = static_cast<int>(record::Compression::kZstd);
BENCHMARK(BM_Write)->Arg(kNone)->Arg(kLz4)->Arg(kZstd)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Read)->Arg(kNone)->Arg(kLz4)->Arg(kZstd)->Unit(benchmark::kMillisecond);

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  birdseye::util::InitLogging("warn");
  if (argc > 1) {
    Load(argv[1]);
    std::fprintf(stderr, "%s: %zu messages, %.1f MB of records, %.1f s of log time\n", argv[1], g_input.messages.size(),
                 g_input.record_bytes / 1e6, g_input.span_s);
  } else {
    Synthesize();
  }
  if (g_input.messages.empty()) {
    std::fprintf(stderr, "no messages to re-write\n");
    return 1;
  }
  benchmark::RunSpecifiedBenchmarks();
  return 0;
}
