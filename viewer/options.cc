#include "viewer/options.h"
#include "core/util/config_error.h"

#include <cmath>
#include <regex>
#include <sstream>

namespace birdseye::viewer {

namespace {

std::string Join(const std::vector<std::string>& items) {
  std::string out;
  for (const auto& s : items) out += (out.empty() ? "" : ",") + s;
  return out.empty() ? "-" : out;
}

}  // namespace

bool ViewerOptions::Check(std::string* why) const {
  auto fail = [why](const std::string& reason) { return util::Reject(why, reason); };
  auto in = [](double v, double lo, double hi) { return std::isfinite(v) && v >= lo && v <= hi; };
  auto got = [](double v) {
    std::ostringstream s;
    s << v;
    return ", got " + s.str();
  };
  if (field_path.empty()) return fail("--field: required (the field layout YAML)");
  if (!keys.Check(why)) return false;  // --secret-key, --aggregator-key
  if (width < 200 || width > 16384) return fail("--width: expected 200..16384 px" + got(width));
  if (height < 150 || height > 16384) return fail("--height: expected 150..16384 px" + got(height));
  if (!in(speed, 0.01, 100)) return fail("--speed: expected 0.01..100 (1 = real time)" + got(speed));
  if (!in(replay_start_s, 0, 1e9)) return fail("--time: expected 0 s or more from the recording's start" + got(replay_start_s));
  if (!in(trail_seconds, 0, 3600)) return fail("--trail: expected 0..3600 s" + got(trail_seconds));
  if (frames < 1 || frames > 100000) return fail("--frames: expected 1..100000" + got(frames));
  if (synthetic_robots < 0 || synthetic_robots > 10000) return fail("--synthetic: expected 0..10000 robots" + got(synthetic_robots));
  if (synthetic_zones < 1 || synthetic_zones > 64) return fail("--synthetic-zones: expected 1..64" + got(synthetic_zones));
  if (!in(bench_seconds, 0, 3600)) return fail("--bench: expected 0..3600 s" + got(bench_seconds));
  for (const auto& c : cameras) {
    static const std::regex kEndpoint("tcp://[^:/]+:[0-9]{1,5}");
    if (!std::regex_match(c, kEndpoint)) return fail("--camera: expected a node's --serve endpoint tcp://HOST:PORT, got '" + c + "'");
  }
  const int feeds = !replay.empty() + !node.empty() + (synthetic_robots > 0);
  if (feeds > 1) return fail("--replay, --node, --synthetic: expected at most one of them");
  return true;
}

std::string ToString(const ViewerOptions& o) {
  std::ostringstream s;
  s << std::boolalpha << "field=" << o.field_path << " zones=" << Join(o.zone_paths);
  if (o.synthetic_robots > 0) {
    s << " feed=synthetic robots=" << o.synthetic_robots << " synthetic_zones=" << o.synthetic_zones;
  } else if (!o.replay.empty()) {
    s << " feed=replay replay=" << o.replay << " time=" << o.replay_start_s << "s speed=" << o.speed << " paused=" << o.paused;
  } else if (!o.node.empty()) {
    s << " feed=node node=" << o.node;
  } else {
    s << " feed=aggregator subscribe=" << o.subscribe;
  }
  s << " window=" << o.width << "x" << o.height << " trail=" << o.trail_seconds << "s panels=" << o.panels
    << " dashboard=" << o.dashboard << " highlight=" << Join({o.highlight.begin(), o.highlight.end()})
    << " follow=" << (o.follow.empty() ? "-" : o.follow);
  if (!o.screenshot.empty()) s << " screenshot=" << o.screenshot << " frames=" << o.frames;
  if (o.bench_seconds > 0) s << " bench=" << o.bench_seconds << "s";
  if (!o.cameras.empty()) s << " cameras=" << Join(o.cameras);
  return s.str();
}

}  // namespace birdseye::viewer
