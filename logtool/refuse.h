#pragma once
// birdseye-log refuse: re-runs fusion on a recording's raw inputs with other settings, so gating
// and noise can be tuned offline (OpenVINS-style replay: the recorded zone frames go through the
// same core as live input, aggregator/ingest_router.h).
//   refuse RECORDING --field FIELD.yaml --out NEW [--accel-sigma X ... | --tracker-options F.yaml]
//          [--rate HZ] [--segment-seconds S]
// reads birdseye/frame, birdseye/status (clock offsets) and birdseye/belief in log-time order,
// hands each to the router with receipt time = its recorded log time, ticks at the recorded
// birdseye/world instants (or every 1/HZ s with --rate), and writes NEW: a folder of segments
// with the same topics and schemas as a live recording (frames, statuses and beliefs again,
// tracks, world, Foxglove topics, events). Then it compares, per robot, the re-fused
// birdseye/track poses with the recorded ones (matched by robot and capture instant).
// With the settings the recording was made with (the defaults unless the aggregator was given
// flags) the re-fused tracks equal the recorded ones.
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "aggregator/aggregator.h"
#include "aggregator/ingest_router.h"
#include "core/record/mcap.h"

namespace CLI {
class App;
}
namespace birdseye::aggregator {
class AggregatorFlags;
}

namespace birdseye::logtool {

struct RefuseOptions {
  std::string recording;                   // MCAP segment or folder of them (required)
  std::string field_path;                  // the field layout the recording was made with (required)
  std::string out;                         // folder for the new segments (required; new or without .mcap files)
  double rate_hz = 0;                      // world-state ticks, Hz (0: at the recorded world states' instants)
  double segment_seconds = 60;             // segment length of NEW, s
  record::Compression compression = record::Compression::kZstd;  // --compression of NEW's chunks
  aggregator::IngestRouterOptions router;  // /map scene rate, clock warning (as the aggregator's)
  aggregator::AggregatorOptions core;      // the fusion settings to re-fuse with
  // True when every option is in range; otherwise false with *why naming the option
  // (--field, --out, --rate, --accel-sigma, ...) and its range.
  bool Check(std::string* why) const;
};

// Re-fused against recorded birdseye/track poses of one robot.
struct PoseDifference {
  std::string robot;
  size_t recorded = 0;  // poses in the recording
  size_t refused = 0;   // poses re-fused
  size_t matched = 0;   // of both, at the same capture instant
  double mean_m = 0, max_m = 0;            // position difference over matched poses, m
  double mean_yaw_rad = 0, max_yaw_rad = 0;  // heading difference (wrapped), rad
};

struct RefuseReport {
  size_t frames = 0, statuses = 0, beliefs = 0, ticks = 0;  // fed to the router
  aggregator::IngestSummary ingest;                          // the router's counters
  std::vector<std::string> segments;                         // written to NEW
  std::vector<PoseDifference> robots;                        // by robot name
};

// Re-fuses options.recording into options.out. False with *why (naming the file or option) when
// the options fail Check, the recording or field file cannot be read, or NEW cannot be written.
// Logs nothing per message; never throws for bad messages (they are counted in ingest).
bool Refuse(const RefuseOptions& options, RefuseReport* report, std::string* why);

// The report as text: what was fed and written, the fusion counters, one line per robot.
void PrintRefuseReport(const RefuseOptions& options, const RefuseReport& report, FILE* out);

// The `refuse` subcommand of birdseye-log: registers it and its flags on app; after parsing,
// Run() when parsed() (exit status 0, or 2 with "birdseye-log: error: WHY" on stderr).
class RefuseCommand {
 public:
  explicit RefuseCommand(CLI::App* app);
  ~RefuseCommand();
  bool parsed() const;
  int Run();

 private:
  CLI::App* command_;
  RefuseOptions options_;
  std::unique_ptr<aggregator::AggregatorFlags> flags_;
};

}  // namespace birdseye::logtool
