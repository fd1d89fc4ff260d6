#include "node/source_spec.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <map>
#include <optional>
#include <string>
#include <type_traits>
#include <vector>

#include "core/util/config_error.h"

namespace birdseye::node {
namespace {

using util::ConfigError;

// "path?key=value&key=value" -> path and parameters.
std::string SplitQuery(const std::string& s, std::map<std::string, std::string>* params) {
  const auto q = s.find('?');
  if (q == std::string::npos) return s;
  std::string rest = s.substr(q + 1);
  size_t start = 0;
  while (start <= rest.size()) {
    const auto amp = rest.find('&', start);
    const std::string kv = rest.substr(start, amp == std::string::npos ? std::string::npos : amp - start);
    const auto eq = kv.find('=');
    if (!kv.empty()) (*params)[kv.substr(0, eq)] = eq == std::string::npos ? "" : kv.substr(eq + 1);
    if (amp == std::string::npos) break;
    start = amp + 1;
  }
  return s.substr(0, q);
}

// The whole of `text` as a number, or nullopt.
template <typename T>
std::optional<T> Whole(const std::string& text) {
  try {
    size_t used = 0;
    if constexpr (std::is_integral_v<T>) {
      const T v = static_cast<T>(std::stoll(text, &used));
      if (used == text.size()) return v;
    } else {
      const T v = static_cast<T>(std::stod(text, &used));
      if (used == text.size() && std::isfinite(v)) return v;
    }
  } catch (const std::exception&) {
  }
  return std::nullopt;
}

// A parameter in [low, high], when present; ConfigError naming the spec and key otherwise.
template <typename T>
std::optional<T> Param(const SourceSpec& s, const std::string& key, T low, T high, const std::string& range) {
  const auto it = s.params.find(key);
  if (it == s.params.end()) return std::nullopt;
  const auto v = Whole<T>(it->second);
  if (!v || *v < low || *v > high) {
    throw ConfigError(ToString(s.kind) + ":" + s.target, key, "expected " + range + ", got '" + it->second + "'");
  }
  return v;
}

struct KindName {
  SourceKind kind;
  const char* name;
  const char* target;                       // what follows the colon, for messages
  std::vector<std::string> params;          // accepted ?key= parameters (none: no query split)
};
const std::vector<KindName>& Kinds() {
  static const std::vector<KindName> kinds = {
      {SourceKind::kImages, "images", "DIR", {}},
      {SourceKind::kVideo, "video", "PATH", {}},
      {SourceKind::kCamera, "camera", "DEVICE", {"width", "height", "fps", "exposure", "gain", "autofocus", "focus", "reopen", "reopen_after", "backoff", "backoff_max"}},
      {SourceKind::kGst, "gst", "PIPELINE", {"drop", "reopen", "reopen_after", "backoff", "backoff_max"}},
      {SourceKind::kSim, "sim", "SCENE", {"frames", "live", "start", "zone"}},
  };
  return kinds;
}
const KindName& Kind(SourceKind kind) {
  for (const auto& k : Kinds()) {
    if (k.kind == kind) return k;
  }
  std::abort();  // every enumerator is listed
}

std::string Join(const std::vector<std::string>& words) {
  std::string out;
  for (size_t i = 0; i < words.size(); ++i) out += (i == 0 ? "" : i + 1 == words.size() ? " or " : ", ") + words[i];
  return out;
}

}  // namespace

std::string ToString(SourceKind kind) { return Kind(kind).name; }

std::optional<SourceKind> ParseSourceKind(const std::string& name) {
  for (const auto& k : Kinds()) {
    if (name == k.name) return k.kind;
  }
  return std::nullopt;
}

SourceSpec ParseSourceSpec(const std::string& spec) {
  std::vector<std::string> forms;
  for (const auto& k : Kinds()) forms.push_back(std::string(k.name) + ":" + k.target);
  const auto colon = spec.find(':');
  if (colon == std::string::npos) throw ConfigError(spec, "", "source needs a kind: " + Join(forms));
  const std::string name = spec.substr(0, colon);
  const auto kind = ParseSourceKind(name);
  if (!kind) {
    std::vector<std::string> names;
    for (const auto& k : Kinds()) names.push_back(k.name);
    throw ConfigError(spec, "", "unknown source kind '" + name + "', expected " + Join(names));
  }
  const KindName& k = Kind(*kind);
  SourceSpec out;
  out.kind = *kind;
  if (*kind == SourceKind::kGst) {
    // A pipeline may hold '?' itself (a URI): only a trailing ?query without blanks or '!' is ours.
    const std::string rest = spec.substr(colon + 1);
    const auto q = rest.rfind('?');
    const bool query = q != std::string::npos && rest.find_first_of(" \t\n!", q) == std::string::npos;
    if (query) SplitQuery(rest.substr(q), &out.params);
    out.target = query ? rest.substr(0, q) : rest;
  } else {
    out.target = k.params.empty() ? spec.substr(colon + 1) : SplitQuery(spec.substr(colon + 1), &out.params);
  }
  if (out.target.empty()) throw ConfigError(spec, "", std::string("expected ") + k.name + ":" + k.target);
  for (const auto& [key, value] : out.params) {
    if (std::find(k.params.begin(), k.params.end(), key) == k.params.end()) {
      throw ConfigError(spec, key, std::string("unknown parameter of ") + k.name + ": sources, expected " + Join(k.params));
    }
  }
  return out;
}

CameraSettings ParseCameraSettings(const SourceSpec& s) {
  CameraSettings c;
  c.device = s.target;
  if (std::all_of(c.device.begin(), c.device.end(), ::isdigit)) {
    const auto index = Whole<int64_t>(c.device);
    if (!index || *index > 1000) throw ConfigError("camera:" + c.device, "", "expected a device path or an index 0..1000");
    c.index = static_cast<int>(*index);
  }
  if (const auto v = Param<int64_t>(s, "width", 1, 16384, "a width of 1..16384 px")) c.width = static_cast<int>(*v);
  if (const auto v = Param<int64_t>(s, "height", 1, 16384, "a height of 1..16384 px")) c.height = static_cast<int>(*v);
  c.fps = Param<double>(s, "fps", 1e-3, 1000, "a frame rate in (0, 1000] Hz");
  c.exposure = Param<double>(s, "exposure", -1e9, 1e9, "a number (the driver's exposure units)");
  c.gain = Param<double>(s, "gain", -1e9, 1e9, "a number (the driver's gain units)");
  if (const auto v = Param<int64_t>(s, "autofocus", 0, 1, "0 (off) or 1 (on)")) c.autofocus = *v == 1;
  c.focus = Param<double>(s, "focus", -1e9, 1e9, "a number (the driver's absolute focus units)");
  return c;
}

GstSettings ParseGstSettings(const SourceSpec& s) {
  GstSettings g;
  g.pipeline = s.target;
  if (const auto v = Param<int64_t>(s, "drop", 0, 1, "0 (every frame) or 1 (the newest only)")) g.drop = *v == 1;
  return g;
}

ReopenSettings ParseReopenSettings(const SourceSpec& s) {
  ReopenSettings r;
  if (const auto v = Param<int64_t>(s, "reopen", 0, 1, "0 (end with the source) or 1 (reopen it)")) r.enabled = *v == 1;
  r.after_s = Param<double>(s, "reopen_after", 0.1, 3600, "0.1..3600 s");
  r.backoff_s = Param<double>(s, "backoff", 0.01, 3600, "0.01..3600 s");
  r.backoff_max_s = Param<double>(s, "backoff_max", 0.01, 3600, "0.01..3600 s");
  return r;
}

SimSettings ParseSimSettings(const SourceSpec& s) {
  SimSettings sim;
  sim.scene_path = s.target;
  if (const auto v = Param<int64_t>(s, "frames", -1, 100'000'000, "a frame count (-1: without end)")) sim.frames = static_cast<int>(*v);
  if (const auto v = Param<int64_t>(s, "live", 0, 1, "0 or 1")) sim.live = *v == 1;
  if (const auto v = Param<int64_t>(s, "start", 0, std::numeric_limits<int64_t>::max(), "a wall time in ns (>= 0)")) sim.start_ns = *v;
  if (s.params.count("zone")) sim.zone = s.params.at("zone");
  return sim;
}

}  // namespace birdseye::node
