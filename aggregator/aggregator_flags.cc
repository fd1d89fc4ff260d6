#include "aggregator/aggregator_flags.h"

#include <algorithm>
#include <variant>

#include <CLI/CLI.hpp>
#include <spdlog/fmt/fmt.h>

#include "core/util/yaml_fields.h"

namespace birdseye::aggregator {

namespace {

using Field = std::variant<double*, int*>;

template <class Options>
struct SettingOf {
  const char* name;  // flag without "--"
  const char* help;
  Field (*field)(Options&);
};
using Setting = SettingOf<AggregatorOptions>;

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
      {"zone-forget", "a zone without frames or statuses this long is dropped from world states, s",
       [](AggregatorOptions& o) -> Field { return &o.zone_forget_s; }},
      {"view-margin", "a zone's view: the hull of the floor/landmark tags it reported, grown by this, m",
       [](AggregatorOptions& o) -> Field { return &o.view_margin_m; }},
      {"zone-conflict", "another zone's detection this far from the primary zone's is not used, m (0: off)",
       [](AggregatorOptions& o) -> Field { return &o.zone_conflict_m; }},
  };
  return table;
}

// One row per IngestLimits field.
const std::vector<SettingOf<IngestLimits>>& LimitTable() {
  using L = IngestLimits;
  static const std::vector<SettingOf<L>> table = {
      {"max-name-length", "longest node id or robot name, characters of [A-Za-z0-9_.-]",
       [](L& o) -> Field { return &o.max_name_length; }},
      {"max-text-length", "longest other text field of a message, bytes", [](L& o) -> Field { return &o.max_text_length; }},
      {"max-detections", "most robot detections in a zone frame", [](L& o) -> Field { return &o.max_detections; }},
      {"max-known-tags", "most known tag ids in a zone frame", [](L& o) -> Field { return &o.max_known_tags; }},
      {"max-objects", "most objects in a robot's belief", [](L& o) -> Field { return &o.max_objects; }},
      {"max-zones", "most node ids known at once; frames and statuses of more are refused",
       [](L& o) -> Field { return &o.max_zones; }},
      {"capture-window", "a frame's capture time (aggregator clock) within receipt +- this, else refused, s",
       [](L& o) -> Field { return &o.capture_window_s; }},
      {"max-clock-offset", "a node status's clock offset beyond +- this is refused, s",
       [](L& o) -> Field { return &o.max_clock_offset_s; }},
      {"max-clock-jump", "a clock offset this far from the accepted one is a jump, refused until it settles, s",
       [](L& o) -> Field { return &o.max_clock_jump_s; }},
      {"clock-jump-settle", "a jumped clock offset is taken once every status agreed on it this long, s",
       [](L& o) -> Field { return &o.clock_jump_settle_s; }},
  };
  return table;
}

template <class Options>
std::string Describe(const std::vector<SettingOf<Options>>& table, Options copy) {
  std::string out;
  for (const auto& s : table) {
    std::visit([&](auto* p) { out += fmt::format("{}{}={}", out.empty() ? "" : " ", s.name, *p); }, s.field(copy));
  }
  return out;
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

std::string DescribeAggregatorOptions(const AggregatorOptions& options) { return Describe(Table(), options); }

void AddLimitFlags(CLI::App* app, IngestLimits* limits) {
  for (const auto& s : LimitTable()) {
    const std::string flag = std::string("--") + s.name;
    std::visit([&](auto* p) { app->add_option(flag, *p, s.help)->capture_default_str(); }, s.field(*limits));
  }
}

std::string DescribeLimits(const IngestLimits& limits) { return Describe(LimitTable(), limits); }

}  // namespace birdseye::aggregator
