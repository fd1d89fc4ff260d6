#include "aggregator/limits.h"

#include <cmath>
#include <cstdlib>

#include <spdlog/fmt/fmt.h>

#include "core/util/config_error.h"

namespace birdseye::aggregator {

bool IngestLimits::Check(std::string* why) const {
  auto fail = [why](const std::string& reason) { return util::Reject(why, reason); };
  if (!(max_name_length >= 1 && max_name_length <= 1024)) return fail("--max-name-length must be within 1..1024 characters");
  if (!(max_text_length >= 1 && max_text_length <= (1 << 20))) return fail("--max-text-length must be within 1..1048576 bytes");
  if (!(max_detections >= 1 && max_detections <= 100000)) return fail("--max-detections must be within 1..100000");
  if (!(max_known_tags >= 1 && max_known_tags <= 100000)) return fail("--max-known-tags must be within 1..100000");
  if (!(max_objects >= 0 && max_objects <= 100000)) return fail("--max-objects must be within 0..100000");
  if (!(max_zones >= 1 && max_zones <= 100000)) return fail("--max-zones must be within 1..100000");
  if (!(capture_window_s > 0 && capture_window_s <= 86400)) return fail("--capture-window must be within (0, 86400] s");
  if (!(max_clock_offset_s > 0 && max_clock_offset_s <= 1e6)) return fail("--max-clock-offset must be within (0, 1e6] s");
  if (!(max_clock_jump_s > 0 && max_clock_jump_s <= max_clock_offset_s)) {
    return fail("--max-clock-jump must be within (0, --max-clock-offset] s");
  }
  if (!(clock_jump_settle_s >= 0 && clock_jump_settle_s <= 86400)) return fail("--clock-jump-settle must be within 0..86400 s");
  return true;
}

bool IsGoodName(std::string_view name, int max_length) {
  if (name.empty() || name.size() > static_cast<size_t>(max_length)) return false;
  for (const char c : name) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' || c == '.' || c == '-';
    if (!ok) return false;
  }
  return true;
}

std::string Printable(std::string_view s, size_t max_chars) {
  std::string out;
  for (size_t i = 0; i < s.size() && i < max_chars; ++i) out += (s[i] >= 0x20 && s[i] < 0x7f) ? s[i] : '?';
  if (s.size() > max_chars) out += "...";
  return out;
}

namespace {

std::optional<Refusal> BadName(const char* what, std::string_view name, const IngestLimits& limits) {
  if (IsGoodName(name, limits.max_name_length)) return std::nullopt;
  return Refusal{"bad_name", fmt::format("{} '{}' ({} bytes): expected 1..{} characters of [A-Za-z0-9_.-]", what, Printable(name),
                                         name.size(), limits.max_name_length)};
}

std::optional<Refusal> TooLong(const char* what, const std::string& text, const IngestLimits& limits) {
  if (text.size() <= static_cast<size_t>(limits.max_text_length)) return std::nullopt;
  return Refusal{"too_long", fmt::format("{} of {} bytes (at most {})", what, text.size(), limits.max_text_length)};
}

std::optional<Refusal> TooMany(const char* reason, const char* what, size_t n, int max) {
  if (n <= static_cast<size_t>(max)) return std::nullopt;
  return Refusal{reason, fmt::format("{} {} (at most {})", n, what, max)};
}

bool Finite(double v, double bound = 1e300) { return std::isfinite(v) && std::abs(v) <= bound; }

// Whether a detection could be fused without poisoning a filter.
bool SaneDetection(const messages::Detection& d) {
  constexpr double kMaxPosition = 1e6;  // m: anything past this is no floor
  const auto& c = d.cov_xy;
  if (!Finite(d.x, kMaxPosition) || !Finite(d.y, kMaxPosition) || !Finite(d.yaw) || !Finite(d.yaw_var) || d.yaw_var < 0) return false;
  for (int k = 0; k < 4; ++k) {
    if (!Finite(c(k / 2, k % 2))) return false;
  }
  const double scale = std::abs(c(0, 0)) + std::abs(c(1, 1));
  return c(0, 0) >= 0 && c(1, 1) >= 0 && std::abs(c(0, 1) - c(1, 0)) <= 1e-9 * scale + 1e-18 &&
         c(0, 0) * c(1, 1) - c(0, 1) * c(1, 0) >= -1e-9 * scale * scale;
}

}  // namespace

std::optional<Refusal> CheckFrame(const messages::ZoneFrame& f, const IngestLimits& limits) {
  if (auto r = BadName("node_id", f.node_id, limits)) return r;
  for (const auto& d : f.detections) {
    if (d.robot.empty()) continue;
    if (auto r = BadName("detection robot", d.robot, limits)) return r;
  }
  if (auto r = TooMany("too_many_detections", "detections", f.detections.size(), limits.max_detections)) return r;
  if (auto r = TooMany("too_many_tags", "known_tags", f.known_tags.size(), limits.max_known_tags)) return r;
  for (const auto& d : f.detections) {
    if (!SaneDetection(d)) {
      return Refusal{"bad_value", fmt::format("node {}: detection of tag {}: x, y, yaw, yaw_var or cov_xy not finite, not "
                                              "within 1e6 m, or the covariance not symmetric non-negative",
                                              f.node_id, d.tag)};
    }
    // A detection's own instant lies within its frame's readout and exposure: a forged one
    // an hour ahead must not freeze the track the frame-time window protects.
    int64_t delay = 0;
    if (d.t_capture_ns != 0 && (__builtin_sub_overflow(d.t_capture_ns, f.t_capture_ns, &delay) || delay < 0 ||
                                delay > kMaxDetectionDelayNs)) {
      return Refusal{"capture_time", fmt::format("node {}: detection of tag {}: its instant is {:.3f} s from the frame's, "
                                                 "expected 0..{:.0f} s (readout + exposure)",
                                                 f.node_id, d.tag, (static_cast<double>(d.t_capture_ns) - static_cast<double>(f.t_capture_ns)) * 1e-9,
                                                 kMaxDetectionDelayNs * 1e-9)};
    }
  }
  return std::nullopt;
}

std::optional<Refusal> CheckStatus(const messages::NodeStatus& s, const IngestLimits& limits) {
  if (auto r = BadName("node_id", s.node_id, limits)) return r;
  const std::pair<const char*, const std::string*> texts[] = {
      {"calibration_id", &s.calibration_id}, {"source_error", &s.source_error},   {"version", &s.version},
      {"config_source", &s.config_source},   {"config_error", &s.config_error},   {"site_revision", &s.site_revision},
      {"serve_endpoint", &s.serve_endpoint}};
  for (const auto& [what, text] : texts) {
    if (auto r = TooLong(what, *text, limits)) {
      r->detail = "node " + s.node_id + ": " + r->detail;
      return r;
    }
  }
  return std::nullopt;
}

std::optional<Refusal> CheckBelief(const messages::Belief& b, const IngestLimits& limits) {
  if (auto r = BadName("robot", b.robot, limits)) return r;
  if (auto r = TooMany("too_many_objects", "objects", b.objects.size(), limits.max_objects)) return r;
  for (const auto& o : b.objects) {
    if (auto r = TooLong("object label", o.label, limits)) {
      r->detail = "robot " + b.robot + ": " + r->detail;
      return r;
    }
  }
  return std::nullopt;
}

std::optional<Refusal> CheckCaptureTime(int64_t capture_ns, int64_t receipt_ns, const IngestLimits& limits) {
  const double off_s = (static_cast<double>(capture_ns) - static_cast<double>(receipt_ns)) * 1e-9;
  if (std::abs(off_s) <= limits.capture_window_s) return std::nullopt;
  return Refusal{"capture_time", fmt::format("capture time {:+.3f} s from receipt (aggregator clock), outside +-{} s (--capture-window)",
                                             off_s, limits.capture_window_s)};
}

std::optional<Refusal> ClockOffsetGuard::Report(int64_t offset_ns, int64_t receipt_ns, const IngestLimits& limits) {
  const double offset_s = offset_ns * 1e-9;
  if (!(std::abs(offset_s) <= limits.max_clock_offset_s)) {
    return Refusal{"clock_offset", fmt::format("clock offset {:+.3f} s beyond +-{} s (--max-clock-offset); {:+.3f} s kept", offset_s,
                                               limits.max_clock_offset_s, offset_ns_ * 1e-9)};
  }
  const auto near = [&](int64_t a, int64_t b) { return std::abs(static_cast<double>(a - b)) * 1e-9 <= limits.max_clock_jump_s; };
  if (!accepted_ || near(offset_ns, offset_ns_)) {
    accepted_ = true;
    offset_ns_ = offset_ns;
    candidate_ = false;  // the accepted value reported again: a jump being watched is off
    return std::nullopt;
  }
  if (!candidate_ || !near(offset_ns, candidate_ns_)) {
    candidate_ = true;
    candidate_ns_ = offset_ns;
    candidate_since_ns_ = receipt_ns;
  }
  const double held_s = (receipt_ns - candidate_since_ns_) * 1e-9;
  if (held_s >= limits.clock_jump_settle_s) {
    offset_ns_ = offset_ns;
    candidate_ = false;
    return std::nullopt;
  }
  return Refusal{"clock_offset", fmt::format("clock offset jumped {:+.3f} s to {:+.3f} s (over --max-clock-jump {} s); {:+.3f} s kept "
                                             "until the new one holds for {} s (--clock-jump-settle)",
                                             (offset_ns - offset_ns_) * 1e-9, offset_s, limits.max_clock_jump_s, offset_ns_ * 1e-9,
                                             limits.clock_jump_settle_s)};
}

}  // namespace birdseye::aggregator
