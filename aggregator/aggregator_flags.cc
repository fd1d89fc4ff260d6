#include "aggregator/aggregator_flags.h"

#include <algorithm>
#include <variant>

#include <CLI/CLI.hpp>
#include <spdlog/fmt/fmt.h>

#include "core/util/yaml_fields.h"

namespace birdseye::aggregator {

namespace {

using Field = std::variant<double*, int*>;

struct Setting {
  const char* name;  // flag without "--"
  const char* help;
  Field (*field)(AggregatorOptions&);
};

// One row per AggregatorOptions field a user may tune.
const std::vector<Setting>& Table() {
  static const std::vector<Setting> table = {
      {"accel-sigma", "tracker: white acceleration noise, m/s^2", [](AggregatorOptions& o) -> Field { return &o.tracker.accel_sigma; }},
      {"yaw-accel-sigma", "tracker: yaw acceleration noise, rad/s^2",
       [](AggregatorOptions& o) -> Field { return &o.tracker.yaw_accel_sigma; }},
      {"gate-chi2", "tracker: Mahalanobis^2 past which a measurement is down-weighted",
       [](AggregatorOptions& o) -> Field { return &o.tracker.gate_chi2; }},
      {"reject-chi2", "tracker: Mahalanobis^2 past which a measurement is rejected",
       [](AggregatorOptions& o) -> Field { return &o.tracker.reject_chi2; }},
      {"min-position-sigma", "tracker: floor on a measurement's position sigma, m",
       [](AggregatorOptions& o) -> Field { return &o.tracker.min_position_sigma; }},
      {"min-yaw-sigma", "tracker: floor on a measurement's yaw sigma, rad",
       [](AggregatorOptions& o) -> Field { return &o.tracker.min_yaw_sigma; }},
      {"reorder-window", "tracker: how late a measurement may arrive and still be put in order, s",
       [](AggregatorOptions& o) -> Field { return &o.tracker.reorder_window_s; }},
      {"stale-after", "zone stale after this long without frames, s", [](AggregatorOptions& o) -> Field { return &o.stale_after_s; }},
      {"coast-after", "track coasting after this long without measurements, s",
       [](AggregatorOptions& o) -> Field { return &o.coast_after_s; }},
      {"lost-after", "track lost after this long without measurements, s", [](AggregatorOptions& o) -> Field { return &o.lost_after_s; }},
      {"confirm-updates", "measurements before a track is confirmed", [](AggregatorOptions& o) -> Field { return &o.confirm_updates; }},
      {"zone-memory", "a zone still sees a robot this long after its last measurement, s",
       [](AggregatorOptions& o) -> Field { return &o.zone_memory_s; }},
      {"contact-hysteresis", "separation beyond touching before contact_end, m",
       [](AggregatorOptions& o) -> Field { return &o.field_events.contact_hysteresis_m; }},
      {"max-pose-age", "another robot's pose older than this is not used for contact, s",
       [](AggregatorOptions& o) -> Field { return &o.field_events.max_pose_age_s; }},
      {"max-step", "a longer gap between poses is no step (no line crossing), s",
       [](AggregatorOptions& o) -> Field { return &o.field_events.max_step_s; }},
      {"moved-threshold", "camera_moved when a zone's floor drift passes this on 2 statuses in a row, mm",
       [](AggregatorOptions& o) -> Field { return &o.moved_threshold_mm; }},
      {"degraded-weight", "a moved (degraded) zone's measurement variances times this until it settles",
       [](AggregatorOptions& o) -> Field { return &o.degraded_weight; }},
  };
  return table;
}

std::string YamlKey(const char* name) {
  std::string key = name;
  std::replace(key.begin(), key.end(), '-', '_');
  return key;
}

}  // namespace

AggregatorFlags::AggregatorFlags(CLI::App* app, AggregatorOptions* options) : options_(options) {
  for (const auto& s : Table()) {
    const std::string flag = std::string("--") + s.name;
    std::visit([&](auto* p) { flags_.push_back(app->add_option(flag, *p, s.help)->capture_default_str()); }, s.field(*options));
  }
  app->add_option("--tracker-options", file_, "YAML file of these settings (keys with _ for -; flags win)");
}

void AggregatorFlags::ApplyFile() const {
  if (file_.empty()) return;
  const YAML::Node root = util::LoadYamlFile(file_);
  if (!root.IsMap()) throw util::ConfigError(file_, "", "expected a map of settings (accel_sigma: 2.0, ...)");
  const auto& table = Table();
  for (const auto& kv : root) {
    const std::string key = kv.first.as<std::string>();
    const auto row = std::find_if(table.begin(), table.end(), [&](const Setting& s) { return YamlKey(s.name) == key; });
    if (row == table.end()) {
      std::string known;
      for (const auto& s : table) known += (known.empty() ? "" : ", ") + YamlKey(s.name);
      throw util::ConfigError(file_, key, "unknown setting; expected one of " + known);
    }
    if (flags_[row - table.begin()]->count() > 0) continue;  // given as a flag: the flag wins
    std::visit([&](auto* p) { *p = util::Require<std::remove_pointer_t<decltype(p)>>(root, key, file_, ""); }, row->field(*options_));
  }
}

std::string DescribeAggregatorOptions(const AggregatorOptions& options) {
  AggregatorOptions copy = options;
  std::string out;
  for (const auto& s : Table()) {
    std::visit([&](auto* p) { out += fmt::format("{}{}={}", out.empty() ? "" : " ", s.name, *p); }, s.field(copy));
  }
  return out;
}

}  // namespace birdseye::aggregator
