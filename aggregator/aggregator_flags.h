#pragma once
// The fusion settings (AggregatorOptions: tracker, track and zone timing, field events) as
// command-line flags and as a YAML file, in one table shared by birdseye-aggregator and
// `birdseye-log refuse`, so both spell every setting the same way with the same default.
//   --accel-sigma, --yaw-accel-sigma, --gate-chi2, --reject-chi2, --min-position-sigma,
//   --min-yaw-sigma, --reorder-window, --stale-after, --coast-after, --lost-after,
//   --confirm-updates, --zone-memory, --contact-hysteresis, --max-pose-age, --max-step,
//   --moved-threshold, --degraded-weight, --zone-forget, --view-margin, --zone-conflict
//   --tracker-options FILE.yaml: any of these keys with '_' for '-' (accel_sigma: 3.0, ...);
//                                flags given on the command line win over the file.
#include <string>
#include <vector>

#include "aggregator/aggregator.h"
#include "aggregator/limits.h"

namespace CLI {
class App;
class Option;
}  // namespace CLI

namespace birdseye::aggregator {

class AggregatorFlags {
 public:
  // Registers the flags and --tracker-options on app, writing into *options; both must outlive
  // this object.
  AggregatorFlags(CLI::App* app, AggregatorOptions* options);
  // After parsing: applies the --tracker-options file (keys not given as flags). Throws
  // util::ConfigError naming the file and key on a missing file, an unknown key or a bad value.
  void ApplyFile() const;

 private:
  AggregatorOptions* options_;
  std::string file_;
  std::vector<CLI::Option*> flags_;  // in the order of the shared table
};

// The effective settings as "name=value" pairs in flag order ("accel-sigma=2 ..."), for the
// start-up echo and refuse's report.
std::string DescribeAggregatorOptions(const AggregatorOptions& options);

// Registers the message limits as flags on app, writing into *limits (which must outlive app):
// --max-name-length, --max-text-length, --max-detections, --max-known-tags, --max-objects,
// --max-zones, --capture-window, --max-clock-offset, --max-clock-jump, --clock-jump-settle.
void AddLimitFlags(CLI::App* app, IngestLimits* limits);
// The limits as "name=value" pairs in flag order, for the start-up echo.
std::string DescribeLimits(const IngestLimits& limits);

}  // namespace birdseye::aggregator
