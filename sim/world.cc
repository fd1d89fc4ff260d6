#include "sim/world.h"

#include <cmath>
#include <fstream>
#include <functional>
#include <limits>
#include <random>

#include <Eigen/Geometry>
#include <yaml-cpp/yaml.h>

#include "core/util/yaml_fields.h"

namespace birdseye::sim {

bool WorldOptions::Check(std::string* why) const {
  auto fail = [why](const std::string& reason) { return util::Reject(why, reason); };
  if (zones_x < 1 || zones_y < 1 || zones_x > 64 || zones_y > 64 || zones_x * zones_y > 64) {
    return fail("--zones (zones_x x zones_y) must be 1..64 cameras in a grid, got " + std::to_string(zones_x) + "x" + std::to_string(zones_y));
  }
  if (!(zone_width > 0.5 && zone_width <= 100)) return fail("zone_width must be within (0.5, 100] m, got " + util::FormatNumber(zone_width));
  if (!(overlap >= 0 && overlap < zone_width)) return fail("overlap must be within [0, zone_width) m, got " + util::FormatNumber(overlap));
  if (width < 160 || height < 120 || width > kMaxSimImageSide || height > kMaxSimImageSide) {
    return fail("--width, --height (width, height) must be within 160x120..8192x8192 px, got " + std::to_string(width) + "x" +
                std::to_string(height));
  }
  if (!(camera_height > 0.5 && camera_height <= kMaxSimCameraHeight)) {
    return fail("--camera-height (camera_height) must be within (0.5, 20] m, got " + util::FormatNumber(camera_height));
  }
  if (robots < 0 || robots > 20) return fail("--robots (robots) must be within 0..20, got " + std::to_string(robots));
  if (!(fps > 0 && fps <= kMaxSimFps)) return fail("--fps (fps) must be within (0, 1000] Hz, got " + util::FormatNumber(fps));
  if (!(floor_tag_size > 0 && floor_tag_size <= field::kMaxTagSize) || !(robot_tag_size > 0 && robot_tag_size <= field::kMaxTagSize)) {
    return fail("--floor-tag, --robot-tag (floor_tag_size, robot_tag_size) must be within (0, 2] m");
  }
  if (!(max_speed >= 0 && max_speed <= kMaxSimSpeed)) {
    return fail("--max-speed (max_speed) must be within [0, 10] m/s, got " + util::FormatNumber(max_speed));
  }
  if (!(readout_time_s >= 0 && readout_time_s <= 1)) {
    return fail("--readout-time (readout_time) must be within [0, 1] s, got " + util::FormatNumber(readout_time_s));
  }
  for (size_t i = 0; i < bumps.size(); ++i) {
    const std::string& zone = bumps[i].zone;
    bool known = false;
    for (int k = 1; k <= zones_x * zones_y; ++k) known = known || zone == "zone" + std::to_string(k);
    if (!known) {
      return fail("bumps[" + std::to_string(i) + "].zone: expected a camera zone1..zone" + std::to_string(zones_x * zones_y) +
                  ", got '" + zone + "'");
    }
    if (!(bumps[i].t_s >= 0) || !std::isfinite(bumps[i].t_s)) return fail("bumps[" + std::to_string(i) + "].t: expected a time >= 0 s");
  }
  return render.Check(why);
}

namespace {

// The least distance, px, from the image border of a floor tag's outline (its black square and
// the white quiet zone around it, one module of eight wide) seen by `cam`; negative when a corner
// falls outside the image or behind the camera.
double TagMarginPx(const WorldCamera& cam, const field::FloorTag& tag) {
  const geometry::Isometry3 polygon_from_tag = tag.PolygonFromTag();
  const geometry::Isometry3 camera_from_polygon = cam.polygon_from_camera.inverse();
  const double h = tag.size / 2 + tag.size / 8;
  double margin = std::numeric_limits<double>::infinity();
  const double corners[4][2] = {{-h, -h}, {h, -h}, {h, h}, {-h, h}};
  for (const auto& corner : corners) {
    const auto px = cam.camera.Project(camera_from_polygon * (polygon_from_tag * Eigen::Vector3d(corner[0], corner[1], 0)));
    if (!px) return -1;
    margin = std::min({margin, px->x(), cam.camera.width - 1 - px->x(), px->y(), cam.camera.height - 1 - px->y()});
  }
  return margin;
}

// Two floor tags in the strip each pair of vertically neighbouring cameras shares, 0.15 zone
// widths either side of the pair's mid-point in x, each at the y that leaves it farthest inside
// both images (searched over the strip). They tie the rows of cameras together, as a person
// setting up a room puts tags where zones overlap: without them the rows share no tag and the
// survey holds each row on one anchor. A tag that cannot lie whole, with its quiet zone and
// 4 px to spare, in both views is left out. Ids continue from *tag_id, skipping the layout's
// robots' tag ids; yaws from `jitter`.
void AddRowTies(World* w, int* tag_id, const std::function<double()>& jitter) {
  const WorldOptions& o = w->options;
  const double size = o.floor_tag_size;
  for (int j = 0; j + 1 < o.zones_y; ++j) {
    for (int i = 0; i < o.zones_x; ++i) {
      const WorldCamera& below = w->cameras[j * o.zones_x + i];
      const WorldCamera& above = w->cameras[(j + 1) * o.zones_x + i];
      const Eigen::Vector3d mid = (below.polygon_from_camera.translation() + above.polygon_from_camera.translation()) / 2;
      const double span = (above.polygon_from_camera.translation() - below.polygon_from_camera.translation()).y() / 2;
      for (const double side : {-1.0, 1.0}) {
        field::FloorTag t;
        t.size = size;
        t.yaw = 0.1 * jitter();
        double best_margin = -1, best_y = mid.y();
        for (double y = mid.y() - span; y <= mid.y() + span; y += 0.002) {
          field::FloorTag c = t;
          c.x = mid.x() + side * 0.15 * o.zone_width - size / 2;
          c.y = y - size / 2;
          const double m = std::min(TagMarginPx(below, c), TagMarginPx(above, c));
          if (m > best_margin) best_margin = m, best_y = y;
        }
        if (best_margin < 4) continue;
        t.x = mid.x() + side * 0.15 * o.zone_width - size / 2;
        t.y = best_y - size / 2;
        while (w->layout.FindRobot(*tag_id)) ++*tag_id;
        t.id = (*tag_id)++;
        w->layout.floor_tags.push_back(t);
      }
    }
  }
}

}  // namespace

World MakeWorld(const WorldOptions& o) {
  World w;
  w.options = o;
  const double aspect = static_cast<double>(o.height) / o.width;
  const double zone_h = o.zone_width * aspect * 1.15;  // cameras see a little more than they own
  const double view_w = o.zone_width + o.overlap;
  w.layout.width = o.zones_x * o.zone_width + o.overlap;
  w.layout.length = o.zones_y * zone_h + o.overlap;
  std::mt19937 rng(o.seed);
  std::uniform_real_distribution<double> jitter(-1, 1);
  int tag_id = 0;
  for (int j = 0; j < o.zones_y; ++j) {
    for (int i = 0; i < o.zones_x; ++i) {
      WorldCamera cam;
      cam.name = "zone" + std::to_string(j * o.zones_x + i + 1);
      auto& c = cam.camera;
      c.width = o.width;
      c.height = o.height;
      // A focal length whose view covers the zone plus the overlap, with a small margin.
      c.fx = c.fy = o.width * o.camera_height / (view_w * 1.08);
      c.fx *= 1.001;
      c.cx = o.width / 2.0 - 0.5 + 2.1 * jitter(rng);
      c.cy = o.height / 2.0 - 0.5 + 2.1 * jitter(rng);
      c.distortion = {-0.08, 0.015, 0.0003 * jitter(rng), 0.0003 * jitter(rng), 0.0};
      c.readout_time_s = o.readout_time_s;
      Eigen::Matrix3d nadir;
      nadir << 1, 0, 0, 0, -1, 0, 0, 0, -1;
      cam.polygon_from_camera = geometry::Isometry3::Identity();
      cam.polygon_from_camera.linear() =
          Eigen::AngleAxisd(0.03 * jitter(rng), Eigen::Vector3d(jitter(rng), jitter(rng), 0).normalized()).toRotationMatrix() *
          Eigen::AngleAxisd(0.02 * jitter(rng), Eigen::Vector3d::UnitZ()).toRotationMatrix() * nadir;
      const double cx = o.overlap / 2 + (i + 0.5) * o.zone_width, cy = o.overlap / 2 + (j + 0.5) * zone_h;
      cam.polygon_from_camera.translation() = Eigen::Vector3d(cx + 0.02 * jitter(rng), cy + 0.02 * jitter(rng), o.camera_height);
      w.cameras.push_back(cam);
      // Six floor tags under each camera, inside the part only it owns.
      for (int ty = 0; ty < 2; ++ty) {
        for (int tx = 0; tx < 3; ++tx) {
          field::FloorTag t;
          t.id = tag_id++;
          t.size = o.floor_tag_size;
          t.x = cx + (tx - 1) * 0.34 * o.zone_width - t.size / 2;
          t.y = cy + (ty - 0.5) * 0.55 * zone_h - t.size / 2;
          t.yaw = 0.1 * jitter(rng);
          w.layout.floor_tags.push_back(t);
        }
      }
    }
  }
  w.layout.robots = StandardRobots(o.robots, o.robot_tag_size);
  AddRowTies(&w, &tag_id, [&] { return jitter(rng); });
  // Something for field events: a finish line across the bottom straights, half way along x,
  // and a square region in the lower-left corner that every lane's corner passes through.
  w.layout.lines.push_back({"finish", {w.layout.width / 2, 0.0}, {w.layout.width / 2, w.layout.length / 2}});
  w.layout.regions.push_back({"corner", {{0, 0}, {1.2, 0}, {1.2, 1.2}, {0, 1.2}}});
  return w;
}

std::vector<RobotState> WorldRobotsAt(const World& w, double t) {
  // Robot k drives a rounded-rectangle lane, inset from the polygon edge, nested by k.
  std::vector<RobotState> out;
  const int n = static_cast<int>(w.layout.robots.size());
  for (int k = 0; k < n; ++k) {
    const double inset = 0.45 + 0.3 * k;
    const double x0 = inset, x1 = w.layout.width - inset, y0 = inset, y1 = w.layout.length - inset;
    const double r = std::max(0.05, std::min({0.35, (x1 - x0) / 2 - 0.01, (y1 - y0) / 2 - 0.01}));
    const double lx = x1 - x0 - 2 * r, ly = y1 - y0 - 2 * r;
    const double perimeter = 2 * lx + 2 * ly + 2 * M_PI * r;
    const double speed = w.options.max_speed * (1.0 - 0.25 * k / std::max(1, n - 1));
    double s = std::fmod(speed * t + perimeter * k / std::max(1, n), perimeter);
    if (s < 0) s += perimeter;
    RobotState st;
    st.name = w.layout.robots[k].name;
    // Counter-clockwise: bottom edge, corner, right edge, corner, top, corner, left, corner.
    const double arc = M_PI / 2 * r;
    const double seg[8] = {lx, arc, ly, arc, lx, arc, ly, arc};
    const double cxs[4] = {x1 - r, x1 - r, x0 + r, x0 + r}, cys[4] = {y0 + r, y1 - r, y1 - r, y0 + r};
    int i = 0;
    while (i < 7 && s > seg[i]) s -= seg[i++];
    const int side = i / 2;
    if (i % 2 == 0) {
      const double dirs[4][2] = {{1, 0}, {0, 1}, {-1, 0}, {0, -1}};
      const double starts[4][2] = {{x0 + r, y0}, {x1, y0 + r}, {x1 - r, y1}, {x0, y1 - r}};
      st.x = starts[side][0] + dirs[side][0] * s;
      st.y = starts[side][1] + dirs[side][1] * s;
      st.yaw = std::atan2(dirs[side][1], dirs[side][0]);
    } else {
      const double a0 = -M_PI / 2 + side * M_PI / 2, a = a0 + s / r;
      st.x = cxs[side] + r * std::cos(a);
      st.y = cys[side] + r * std::sin(a);
      st.yaw = a + M_PI / 2;
    }
    st.yaw = geometry::WrapAngle(st.yaw);
    out.push_back(st);
  }
  return out;
}

ZoneScene CameraScene(const World& w, size_t camera) {
  ZoneScene s;
  s.options.width = w.options.width;
  s.options.height = w.options.height;
  s.options.fps = w.options.fps;
  s.options.readout_time_s = w.options.readout_time_s;
  s.options.render = w.options.render;
  s.options.seed = w.options.seed + static_cast<uint32_t>(camera) * 7919;
  s.options.render.seed = s.options.seed;
  s.options.render.survey_seed = w.options.seed;  // one floor, seen by every camera
  s.camera = w.cameras[camera].camera;
  s.polygon_from_camera = w.cameras[camera].polygon_from_camera;
  s.layout = w.layout;
  for (CameraBump b : w.options.bumps) {
    if (b.zone != w.cameras[camera].name) continue;
    b.zone.clear();
    s.options.bumps.push_back(b);
  }
  return s;
}

void SaveWorldOptions(const std::string& path, const WorldOptions& o) {
  YAML::Emitter out;
  out << YAML::Precision(17) << YAML::BeginMap;
  out << YAML::Key << "kind" << YAML::Value << "world";
  out << YAML::Key << "zones_x" << YAML::Value << o.zones_x << YAML::Key << "zones_y" << YAML::Value << o.zones_y;
  out << YAML::Key << "zone_width" << YAML::Value << o.zone_width << YAML::Key << "overlap" << YAML::Value << o.overlap;
  out << YAML::Key << "width" << YAML::Value << o.width << YAML::Key << "height" << YAML::Value << o.height;
  out << YAML::Key << "camera_height" << YAML::Value << o.camera_height;
  out << YAML::Key << "floor_tag_size" << YAML::Value << o.floor_tag_size;
  out << YAML::Key << "robot_tag_size" << YAML::Value << o.robot_tag_size;
  out << YAML::Key << "robots" << YAML::Value << o.robots << YAML::Key << "max_speed" << YAML::Value << o.max_speed;
  out << YAML::Key << "fps" << YAML::Value << o.fps << YAML::Key << "seed" << YAML::Value << o.seed;
  out << YAML::Key << "readout_time" << YAML::Value << o.readout_time_s;
  EmitRenderOptions(&out, o.render);
  EmitBumps(&out, o.bumps, true);
  out << YAML::EndMap;
  std::ofstream file(path);
  if (!file) throw util::ConfigError(path, "", "cannot open for writing");
  file << "# birdseye simulated multi-zone world\n" << out.c_str() << "\n";
}

WorldOptions LoadWorldOptions(const std::string& path) {
  const YAML::Node n = util::LoadYamlFile(path);
  using util::OptionalInteger;
  using util::OptionalNumber;
  util::CheckKeys(n, {"kind", "zones_x", "zones_y", "zone_width", "overlap", "width", "height", "camera_height", "floor_tag_size",
                      "robot_tag_size", "robots", "max_speed", "fps", "seed", "supersample", "blur_sigma_px", "noise_sigma", "bumps",
                      "readout_time", "exposure", "exposure_samples", "jpeg_quality", "gain", "read_noise", "full_well", "defocus_px",
                      "vignetting", "tag_scale", "tag_height_error", "tag_tilt_deg", "survey_sigma"},
                  path, "");
  if (util::Optional<std::string>(n, "kind", "", path, "") != "world") throw util::ConfigError(path, "kind", "expected 'world'");
  WorldOptions o;
  o.zones_x = static_cast<int>(OptionalInteger(n, "zones_x", o.zones_x, 1, 64, path, ""));
  o.zones_y = static_cast<int>(OptionalInteger(n, "zones_y", o.zones_y, 1, 64, path, ""));
  util::Range zone_width = util::Within(0.5, 100, "m");
  zone_width.lo_open = true;
  o.zone_width = OptionalNumber(n, "zone_width", o.zone_width, zone_width, path, "");
  util::Range overlap = util::Within(0, o.zone_width, "m");
  overlap.hi_open = true;
  o.overlap = OptionalNumber(n, "overlap", o.overlap, overlap, path, "");
  o.width = static_cast<int>(OptionalInteger(n, "width", o.width, 160, kMaxSimImageSide, path, ""));
  o.height = static_cast<int>(OptionalInteger(n, "height", o.height, 120, kMaxSimImageSide, path, ""));
  util::Range height = util::Within(0.5, kMaxSimCameraHeight, "m");
  height.lo_open = true;
  o.camera_height = OptionalNumber(n, "camera_height", o.camera_height, height, path, "");
  ReadSharedSimKeys(n, path, &o);
  o.bumps = ReadBumps(n, path, true);
  std::string why;
  if (!o.Check(&why)) throw util::ConfigError(path, "", why);
  return o;
}

SimFileKind LoadSimFileKind(const std::string& path) {
  const YAML::Node n = util::LoadYamlFile(path);
  if (!n.IsMap()) throw util::ConfigError(path, "", "expected a map of scene or world options");
  const std::string kind = util::Optional<std::string>(n, "kind", "", path, "");
  if (kind == "world") return SimFileKind::kWorld;
  if (kind.empty() && !n["kind"]) return SimFileKind::kScene;
  throw util::ConfigError(path, "kind", "expected 'world' (a world file) or no kind (a zone scene file), got '" + kind + "'");
}

}  // namespace birdseye::sim
