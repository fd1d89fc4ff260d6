#include "fleet/fleet.h"

#include <cmath>
#include <limits>
#include <regex>
#include <set>

#include <nlohmann/json.hpp>

#include "core/report/table.h"
#include "core/util/config_error.h"

namespace birdseye::fleet {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

double Seconds(int64_t ns) { return ns * 1e-9; }

std::string Join(const std::vector<std::string>& parts, const std::string& separator) {
  std::string out;
  for (const auto& p : parts) {
    if (!out.empty()) out += separator;
    out += p;
  }
  return out;
}

// Seconds since the aggregator's last frame from the zone at now_ns (local clock): its age in the
// world state plus the world's own age; NaN when it never delivered one.
double ZoneSilentSeconds(const Heard& heard, const messages::ZoneHealth& z, int64_t now_ns) {
  if (z.last_frame_ns == 0 || !heard.world) return kNaN;
  return std::max(0.0, Seconds(heard.world->t_ns - z.last_frame_ns)) + Seconds(now_ns - heard.world_received_ns);
}

// Why one node is bad; empty when it is not.
std::vector<std::string> Problems(const NodeLine& line, const Heard& heard, int64_t now_ns, const std::optional<Version>& aggregator,
                                  const VerdictOptions& o) {
  std::vector<std::string> out;
  const auto& s = line.status;
  const auto& z = line.zone;
  std::vector<std::string> stale;
  if (!s) {
    stale.push_back("no status heard");
  } else if (line.last_seen_s > o.stale_after_s) {
    stale.push_back(report::Format("no status for %.1f s", line.last_seen_s));
  }
  const bool fresh = s && line.last_seen_s <= o.stale_after_s;
  if (z && z->stale && fresh && z->frames == 0 && s->config_source.empty()) {
    // Heard, but never a frame: a node serving its camera before it has a zone (set-up).
    out.push_back("camera-only: no zone yet, so no frames");
  } else if (z && z->stale) {
    const double silent = ZoneSilentSeconds(heard, *z, now_ns);
    stale.push_back(std::isfinite(silent) ? report::Format("no frame at the aggregator for %.1f s", silent)
                                          : std::string("no frame at the aggregator yet"));
  }
  if (!stale.empty()) out.push_back("stale: " + Join(stale, ", "));

  if (z && z->degraded) {
    out.push_back(report::Format("moved: camera_moved raised, floor drift %.1f mm", z->drift_floor_mm));
  } else if (s && s->drift_tags > 0 && s->drift_floor_mm > o.moved_threshold_mm) {
    out.push_back(report::Format("moved: floor drift %.1f mm > %.1f mm (%u tags)", s->drift_floor_mm, o.moved_threshold_mm,
                                 s->drift_tags));
  }

  if (s && aggregator) {
    const auto v = ParseVersion(s->version);
    if (s->version.empty()) {
      out.push_back("version: none reported (the aggregator runs " + ToString(*aggregator) + ")");
    } else if (!v) {
      out.push_back("version: unreadable '" + s->version + "'");
    } else if (!SameBuild(*v, *aggregator)) {
      out.push_back("version: " + ToString(*v) + ", the aggregator runs " + ToString(*aggregator));
    }
  }

  const std::string config_error = s && !s->config_error.empty() ? s->config_error : z ? z->config_error : "";
  if (!config_error.empty()) out.push_back("config refused: " + config_error);

  if (s && s->camera_state != messages::CameraState::kOk) {
    std::string camera = "camera: " + ToString(s->camera_state);
    if (!s->source_error.empty()) camera += " (" + s->source_error + ")";
    out.push_back(camera);
  }
  return out;
}

std::string Number(const char* format, double v) { return std::isfinite(v) ? report::Format(format, v) : std::string("-"); }

std::string VersionCell(const std::string& line) {
  if (line.empty()) return "-";
  const auto v = ParseVersion(line);
  if (!v) return line;
  return v->git.empty() ? v->number : v->number + " " + v->git;
}

std::string DriftCell(const NodeLine& n) {
  if (n.status && n.status->drift_tags > 0) {
    return report::Format("%.1fmm %.2fpx %ut", n.status->drift_floor_mm, n.status->drift_px, n.status->drift_tags);
  }
  if (n.zone && n.zone->degraded) return report::Format("%.1fmm %.2fpx", n.zone->drift_floor_mm, n.zone->drift_px);
  return "-";
}

std::string ConfigCell(const NodeLine& n) {
  if (!n.status || n.status->config_source.empty()) return "-";
  std::string c = n.status->config_source;
  if (!n.status->site_revision.empty()) c += " " + n.status->site_revision.substr(0, 8);
  return c;
}

// A JSON number, or null for NaN and infinities (JSON has neither).
nlohmann::json JsonNumber(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

}  // namespace

bool VerdictOptions::Check(std::string* why) const {
  if (!(stale_after_s > 0 && stale_after_s <= 3600)) {
    return util::Reject(why, "--stale-after must be within (0, 3600] s, got " + util::FormatNumber(stale_after_s));
  }
  if (!(moved_threshold_mm > 0 && moved_threshold_mm <= 1000)) {
    return util::Reject(why, "--moved-threshold must be within (0, 1000] mm, got " + util::FormatNumber(moved_threshold_mm));
  }
  return true;
}

bool Heard::Feed(const messages::NodeStatus& s, int64_t received_ns) {
  if (s.node_id.empty()) return false;
  statuses[s.node_id] = {s, received_ns};
  last_received_ns = std::max(last_received_ns, received_ns);
  ++messages;
  return true;
}

void Heard::Feed(const messages::WorldState& w, int64_t received_ns) {
  world = w;
  world_received_ns = received_ns;
  last_received_ns = std::max(last_received_ns, received_ns);
  ++messages;
}

std::optional<Version> ParseVersion(const std::string& line) {
  static const std::regex form(R"(^(\S+) ([0-9][^ ()]*)(?: \(git ([^ ()]+)\))?$)");
  std::smatch m;
  if (!std::regex_match(line, m, form)) return std::nullopt;
  return Version{m[1].str(), m[2].str(), m[3].matched ? m[3].str() : ""};
}

std::string ToString(const Version& v) { return v.git.empty() ? v.number : v.number + " (git " + v.git + ")"; }

bool SameBuild(const Version& a, const Version& b) { return a.number == b.number && a.git == b.git; }

FleetReport Judge(const Heard& heard, int64_t now_ns, const std::string& endpoint, const VerdictOptions& o) {
  FleetReport r;
  r.endpoint = endpoint;
  r.aggregator_last_seen_s = heard.messages ? Seconds(now_ns - heard.last_received_ns) : kNaN;
  r.heard = heard.messages > 0 && r.aggregator_last_seen_s <= o.stale_after_s;
  r.malformed = heard.malformed;
  if (heard.world) r.aggregator_version = heard.world->aggregator_version;
  const auto aggregator = ParseVersion(r.aggregator_version);

  std::set<std::string> ids;
  for (const auto& [id, s] : heard.statuses) ids.insert(id);
  if (heard.world) {
    for (const auto& z : heard.world->zones) ids.insert(z.node_id);
  }
  for (const auto& id : ids) {
    NodeLine line;
    line.node_id = id;
    if (const auto it = heard.statuses.find(id); it != heard.statuses.end()) {
      line.status = it->second.status;
      line.last_seen_s = Seconds(now_ns - it->second.received_ns);
    }
    if (heard.world) {
      for (const auto& z : heard.world->zones) {
        if (z.node_id == id) line.zone = z;
      }
    }
    if (!line.status) line.last_seen_s = line.zone ? ZoneSilentSeconds(heard, *line.zone, now_ns) : kNaN;
    line.problems = Problems(line, heard, now_ns, aggregator, o);
    r.nodes.push_back(std::move(line));
  }

  std::vector<std::string> bad;
  for (const auto& n : r.nodes) {
    if (!n.ok()) bad.push_back(n.node_id);
  }
  if (!r.heard) {
    r.verdict = Verdict::kUnreachable;
    r.summary = heard.messages == 0
                    ? "nothing heard from " + endpoint + " (is the aggregator running, and is this its --publish endpoint?)"
                    : report::Format("nothing heard from %s for %.1f s (the aggregator stopped publishing)", endpoint.c_str(),
                                     r.aggregator_last_seen_s);
  } else if (!bad.empty()) {
    r.verdict = Verdict::kBad;
    r.summary = report::Format("%zu of %zu nodes bad: ", bad.size(), r.nodes.size()) + Join(bad, ", ");
  } else {
    r.verdict = Verdict::kOk;
    r.summary = r.nodes.empty() ? std::string("no nodes: the aggregator knows no zone yet")
                                : report::Format("%zu node%s, all OK", r.nodes.size(), r.nodes.size() == 1 ? "" : "s");
  }
  return r;
}

std::string ToText(const FleetReport& r) {
  std::string out = "aggregator " + r.endpoint + ": ";
  if (r.aggregator_version.empty()) {
    out += r.heard ? "version unknown (no world state heard)" : "not heard";
  } else {
    out += r.aggregator_version;
  }
  if (std::isfinite(r.aggregator_last_seen_s)) out += report::Format(", last heard %.1f s ago", r.aggregator_last_seen_s);
  if (r.malformed) out += report::Format(", %llu malformed messages", static_cast<unsigned long long>(r.malformed));
  out += "\n";
  if (!r.nodes.empty()) {
    using report::Align;
    report::Table t({{"node", "", Align::kLeft},
                     {"version", "", Align::kLeft},
                     {"uptime"},
                     {"fps"},
                     {"temp_C"},
                     {"offset_ms"},
                     {"rtt_ms"},
                     {"calibration", "", Align::kLeft},
                     {"drift(floor,px,tags)", "", Align::kLeft},
                     {"config", "", Align::kLeft},
                     {"camera", "", Align::kLeft},
                     {"seen_s"},
                     {"state", "", Align::kLeft}});
    for (const auto& n : r.nodes) {
      const messages::NodeStatus* s = n.status ? &*n.status : nullptr;
      const std::string calibration = s && !s->calibration_id.empty() ? s->calibration_id
                                      : n.zone && !n.zone->calibration_id.empty() ? n.zone->calibration_id
                                                                                  : "-";
      t.AddRow({n.node_id, s ? VersionCell(s->version) : "-", s && s->uptime_s > 0 ? FormatUptime(s->uptime_s) : "-",
                s ? Number("%.1f", s->fps) : n.zone ? Number("%.1f", n.zone->fps) : "-",
                s ? Number("%.1f", s->cpu_temperature_c) : "-",
                s && s->clock_offset_ns != 0 ? Number("%+.2f", s->clock_offset_ns * 1e-6) : "-",
                s && s->clock_rtt_ms > 0 ? Number("%.1f", s->clock_rtt_ms) : "-", calibration, DriftCell(n), ConfigCell(n),
                s ? ToString(s->camera_state) : "-", std::isfinite(n.last_seen_s) ? Number("%.1f", n.last_seen_s) : "never",
                n.ok() ? "ok" : Join(n.problems, "; ")});
    }
    out += t.ToText();
  }
  out += "verdict: " + r.summary + "\n";
  return out;
}

std::string ToJson(const FleetReport& r) {
  using nlohmann::json;
  json nodes = json::array();
  for (const auto& n : r.nodes) {
    json j;
    j["node_id"] = n.node_id;
    j["ok"] = n.ok();
    j["silent"] = !n.status.has_value();
    j["problems"] = n.problems;
    j["last_seen_s"] = JsonNumber(n.last_seen_s);
    j["stale"] = n.zone ? json(n.zone->stale) : json(nullptr);
    j["degraded"] = n.zone ? json(n.zone->degraded) : json(nullptr);
    const messages::NodeStatus* s = n.status ? &*n.status : nullptr;
    j["version"] = s ? json(s->version) : json(nullptr);
    j["uptime_s"] = s ? JsonNumber(s->uptime_s) : json(nullptr);
    j["fps"] = s ? JsonNumber(s->fps) : n.zone ? JsonNumber(n.zone->fps) : json(nullptr);
    j["cpu_temperature_c"] = s ? JsonNumber(s->cpu_temperature_c) : json(nullptr);
    j["clock_offset_ms"] = s && s->clock_offset_ns != 0 ? json(s->clock_offset_ns * 1e-6) : json(nullptr);
    j["clock_rtt_ms"] = s ? JsonNumber(s->clock_rtt_ms) : json(nullptr);
    j["calibration_id"] = s ? s->calibration_id : n.zone ? n.zone->calibration_id : "";
    if (s && s->drift_tags > 0) {
      j["drift"] = {{"floor_mm", JsonNumber(s->drift_floor_mm)},
                    {"px", JsonNumber(s->drift_px)},
                    {"mm", JsonNumber(s->drift_mm)},
                    {"tags", s->drift_tags}};
    } else {
      j["drift"] = nullptr;
    }
    j["config_source"] = s ? s->config_source : "";
    j["config_error"] = s && !s->config_error.empty() ? s->config_error : n.zone ? n.zone->config_error : "";
    j["site_revision"] = s ? s->site_revision : "";
    j["camera_state"] = s ? json(ToString(s->camera_state)) : json(nullptr);
    j["serve_endpoint"] = s ? s->serve_endpoint : "";
    j["reregistrations"] = s ? json(s->reregistrations) : json(nullptr);
    j["source_reopens"] = s ? json(s->source_reopens) : json(nullptr);
    j["bad_frames"] = s ? json(s->bad_frames) : json(nullptr);
    j["dropped_frames"] = s ? json(s->dropped_frames) : json(nullptr);
    nodes.push_back(std::move(j));
  }
  json out;
  out["aggregator"] = {{"endpoint", r.endpoint},
                       {"heard", r.heard},
                       {"version", r.aggregator_version},
                       {"last_seen_s", JsonNumber(r.aggregator_last_seen_s)},
                       {"malformed", r.malformed}};
  out["nodes"] = std::move(nodes);
  out["verdict"] = {{"exit", static_cast<int>(r.verdict)}, {"ok", r.verdict == Verdict::kOk}, {"summary", r.summary}};
  return out.dump();
}

std::string FormatUptime(double seconds) {
  if (!std::isfinite(seconds) || seconds < 0) return "-";
  const auto s = static_cast<long long>(seconds);
  if (s < 60) return report::Format("%llds", s);
  if (s < 3600) return report::Format("%lldm%02llds", s / 60, s % 60);
  if (s < 86400) return report::Format("%lldh%02lldm", s / 3600, s % 3600 / 60);
  return report::Format("%lldd%02lldh", s / 86400, s % 86400 / 3600);
}

}  // namespace birdseye::fleet
