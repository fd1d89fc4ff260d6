#include "sim/scene.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <random>

#include <Eigen/Geometry>
#include <yaml-cpp/yaml.h>

#include "core/util/yaml_fields.h"
#include "sim/world.h"  // WorldOptions, for ReadSharedSimKeys

namespace birdseye::sim {

bool ZoneSceneOptions::Check(std::string* why) const {
  auto fail = [why](const std::string& reason) { return util::Reject(why, reason); };
  const auto got = [](double v) {
    char text[64];
    std::snprintf(text, sizeof(text), ", got %g", v);
    return std::string(text);
  };
  if (width < 64 || height < 64 || width > kMaxSimImageSide || height > kMaxSimImageSide) {
    return fail("--width, --height (width, height) must be within 64.." + std::to_string(kMaxSimImageSide) + " px, got " +
                std::to_string(width) + "x" + std::to_string(height));
  }
  if (!(hfov_deg > 10 && hfov_deg < 170)) return fail("--hfov (hfov_deg) must be within (10, 170) degrees" + got(hfov_deg));
  if (model == geometry::LensModel::kPinhole && hfov_deg > 120) return fail("--hfov (hfov_deg) of a pinhole lens must be at most 120 degrees" + got(hfov_deg));
  if (!(camera_height > 0.5 && camera_height <= kMaxSimCameraHeight)) {
    return fail("--camera-height (camera_height) must be within (0.5, " + util::FormatNumber(kMaxSimCameraHeight) + "] m" + got(camera_height));
  }
  if (!(std::abs(tilt_deg) < 90)) return fail("--tilt (tilt_deg) must be within (-90, 90) degrees" + got(tilt_deg));
  if (!(floor_tag_size > 0 && floor_tag_size <= field::kMaxTagSize)) {
    return fail("--floor-tag (floor_tag_size) must be within (0, 2] m" + got(floor_tag_size));
  }
  if (!(robot_tag_size > 0 && robot_tag_size <= field::kMaxTagSize)) {
    return fail("--robot-tag (robot_tag_size) must be within (0, 2] m" + got(robot_tag_size));
  }
  if (robots < 0 || robots > 20) return fail("--robots (robots) must be within 0..20, got " + std::to_string(robots));
  if (!(fps > 0 && fps <= kMaxSimFps)) return fail("--fps (fps) must be within (0, " + util::FormatNumber(kMaxSimFps) + "] Hz" + got(fps));
  if (!(max_speed >= 0 && max_speed <= kMaxSimSpeed)) {
    return fail("--max-speed (max_speed) must be within [0, " + util::FormatNumber(kMaxSimSpeed) + "] m/s" + got(max_speed));
  }
  if (!(readout_time_s >= 0 && readout_time_s <= 1)) return fail("--readout-time (readout_time) must be within [0, 1] s" + got(readout_time_s));
  for (size_t i = 0; i < bumps.size(); ++i) {
    const auto& b = bumps[i];
    const std::string at = "bumps[" + std::to_string(i) + "]";
    if (!(b.t_s >= 0) || !std::isfinite(b.t_s)) return fail(at + ".t must be a time >= 0 s" + got(b.t_s));
    if (!b.zone.empty()) return fail(at + ".zone: only world files name a zone, got '" + b.zone + "'");
    for (const double v : {b.dx, b.dy, b.dz, b.droll_deg, b.dpitch_deg, b.dyaw_deg}) {
      if (!std::isfinite(v)) return fail(at + ": dx, dy, dz, droll, dpitch, dyaw must be finite" + got(v));
    }
  }
  return render.Check(why);
}

geometry::Isometry3 BumpedPose(const geometry::Isometry3& polygon_from_camera, const std::vector<CameraBump>& bumps,
                               double t_s, const std::string& zone) {
  std::vector<const CameraBump*> due;
  for (const auto& b : bumps) {
    if (b.zone == zone && b.t_s <= t_s) due.push_back(&b);
  }
  std::stable_sort(due.begin(), due.end(), [](const CameraBump* a, const CameraBump* b) { return a->t_s < b->t_s; });
  geometry::Isometry3 pose = polygon_from_camera;
  const double rad = M_PI / 180;
  for (const CameraBump* b : due) {
    const Eigen::Matrix3d turn = (Eigen::AngleAxisd(b->dyaw_deg * rad, Eigen::Vector3d::UnitZ()) *
                                  Eigen::AngleAxisd(b->dpitch_deg * rad, Eigen::Vector3d::UnitY()) *
                                  Eigen::AngleAxisd(b->droll_deg * rad, Eigen::Vector3d::UnitX()))
                                     .toRotationMatrix();
    pose.linear() = turn * pose.linear();
    pose.translation() += Eigen::Vector3d(b->dx, b->dy, b->dz);
  }
  return pose;
}

size_t BumpsBefore(const std::vector<CameraBump>& bumps, double t_s, const std::string& zone) {
  return static_cast<size_t>(
      std::count_if(bumps.begin(), bumps.end(), [&](const CameraBump& b) { return b.zone == zone && b.t_s <= t_s; }));
}

geometry::Isometry3 TruePoseAt(const ZoneScene& scene, double t_s) {
  return BumpedPose(scene.polygon_from_camera, scene.options.bumps, t_s);
}

ZoneScene MakeZoneScene(const ZoneSceneOptions& o) {
  ZoneScene s;
  s.options = o;
  s.options.render.survey_seed = o.seed;
  auto& c = s.camera;
  c.model = o.model;
  c.width = o.width;
  c.height = o.height;
  const double half = o.hfov_deg * M_PI / 360;
  if (o.model == geometry::LensModel::kFisheye) {
    c.fx = c.fy = (o.width / 2.0) / half;  // equidistant: r = f * theta
    c.distortion = {0.021, -0.0048, 0.0011, -0.0002};
  } else {
    c.fx = c.fy = (o.width / 2.0) / std::tan(half);
    c.distortion = {-0.11, 0.028, 0.0004, -0.0003, -0.002};
  }
  c.fx *= 1.0015;  // slightly non-square pixels and an off-centre principal point, as real lenses
  c.cx = o.width / 2.0 - 0.5 + 3.7;
  c.cy = o.height / 2.0 - 0.5 - 2.9;
  c.readout_time_s = o.readout_time_s;

  // Ground footprint of the view at nadir, used to place tags and lanes.
  const double view_w = 2 * o.camera_height * std::tan(std::min(half, 0.9));
  const double view_h = view_w * o.height / o.width;
  const double margin = 0.3;
  s.layout.width = view_w + 2 * margin;
  s.layout.length = view_h + 2 * margin;
  const Eigen::Vector3d centre(s.layout.width / 2, s.layout.length / 2, o.camera_height);

  std::mt19937 rng(o.seed);
  std::uniform_real_distribution<double> jitter(-1, 1);
  const double tilt = o.tilt_deg * M_PI / 180;
  // Nadir: camera x = polygon x, camera y = -polygon y, camera z = -polygon z.
  Eigen::Matrix3d nadir;
  nadir << 1, 0, 0, 0, -1, 0, 0, 0, -1;
  const Eigen::Matrix3d tilt_r = (Eigen::AngleAxisd(tilt, Eigen::Vector3d(std::cos(0.7), std::sin(0.7), 0)) *
                                  Eigen::AngleAxisd(0.02 * jitter(rng), Eigen::Vector3d::UnitZ()))
                                     .toRotationMatrix();
  s.polygon_from_camera = geometry::Isometry3::Identity();
  s.polygon_from_camera.linear() = tilt_r * nadir;
  s.polygon_from_camera.translation() = centre + Eigen::Vector3d(0.03 * jitter(rng), 0.03 * jitter(rng), 0);

  // Floor tags on a 4 x 3 grid over the view, a little turned.
  int id = 0;
  for (int j = 0; j < 3; ++j) {
    for (int i = 0; i < 4; ++i) {
      field::FloorTag t;
      t.id = id++;
      t.size = o.floor_tag_size;
      t.x = margin + (0.1 + 0.8 * i / 3.0) * view_w - t.size / 2;
      t.y = margin + (0.16 + 0.68 * j / 2.0) * view_h - t.size / 2;
      t.yaw = 0.15 * jitter(rng);
      s.layout.floor_tags.push_back(t);
    }
  }
  s.layout.robots = StandardRobots(o.robots, o.robot_tag_size);
  return s;
}

std::vector<field::Robot> StandardRobots(int n, double tag_size) {
  std::vector<field::Robot> robots;
  for (int r = 0; r < n; ++r) {
    field::Robot robot;
    robot.name = "r" + std::to_string(r + 1);
    robot.tag = 100 + r;
    robot.size = tag_size;
    robot.height = n > 1 ? 0.08 + 0.12 * r / (n - 1) : 0.12;
    robot.radius = 0.09;
    robots.push_back(robot);
  }
  return robots;
}

std::vector<RobotState> RobotsAt(const ZoneScene& scene, double t) {
  // Robot k drives an ellipse around the view centre; lanes are nested, speeds differ.
  std::vector<RobotState> out;
  const double cx = scene.layout.width / 2, cy = scene.layout.length / 2;
  const double span_x = scene.layout.width / 2 - 0.55, span_y = scene.layout.length / 2 - 0.5;
  const int n = static_cast<int>(scene.layout.robots.size());
  for (int k = 0; k < n; ++k) {
    const double f = n > 1 ? static_cast<double>(k) / (n - 1) : 0.5;
    const double a = span_x * (1.0 - 0.45 * f), b = span_y * (1.0 - 0.45 * f);
    const double perimeter = M_PI * (3 * (a + b) - std::sqrt((3 * a + b) * (a + 3 * b)));
    const double speed = scene.options.max_speed * (1.0 - 0.4 * f);
    const double dir = (k % 2) ? -1.0 : 1.0;
    const double phase = dir * 2 * M_PI * speed * t / perimeter + 2.1 * k;
    RobotState s;
    s.name = scene.layout.robots[k].name;
    s.x = cx + a * std::cos(phase);
    s.y = cy + b * std::sin(phase);
    s.yaw = std::atan2(dir * b * std::cos(phase), -dir * a * std::sin(phase));
    out.push_back(s);
  }
  return out;
}

bool TagInView(const ZoneScene& scene, const RobotState& state) {
  const field::Robot* robot = nullptr;
  for (const auto& r : scene.layout.robots) {
    if (r.name == state.name) robot = &r;
  }
  if (!robot) return false;
  const geometry::Isometry3 camera_from_polygon = scene.polygon_from_camera.inverse();
  const double c = std::cos(state.yaw), s = std::sin(state.yaw);
  for (const auto& corner : field::TagCornersInTag(robot->size)) {
    const Eigen::Vector3d p(state.x + c * corner.x() - s * corner.y(), state.y + s * corner.x() + c * corner.y(),
                            robot->height);
    const auto px = scene.camera.Project(camera_from_polygon * p);
    if (!px || px->x() < 2 || px->y() < 2 || px->x() > scene.camera.width - 3 || px->y() > scene.camera.height - 3) {
      return false;
    }
  }
  return true;
}

std::vector<geometry::Isometry3> BoardPoses(const geometry::CameraModel& camera, const BoardSpec& board,
                                            int n, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u01(0, 1);
  std::vector<Eigen::Vector3d> outline;
  double bw, bh;
  if (board.kind == BoardSpec::Kind::kChessboard) {
    bw = (board.cols + 1) * board.square;
    bh = (board.rows + 1) * board.square;
    for (double x : {-board.square * 1.6, (board.cols + 0.6) * board.square}) {
      for (double y : {-board.square * 1.6, (board.rows + 0.6) * board.square}) outline.emplace_back(x, y, 0);
    }
  } else {
    bw = board.cols * board.square;
    bh = board.rows * board.square;
    for (double x : {-0.5 * board.square, bw + 0.5 * board.square}) {
      for (double y : {-0.5 * board.square, bh + 0.5 * board.square}) outline.emplace_back(x, y, 0);
    }
  }
  const Eigen::Vector3d board_centre(board.kind == BoardSpec::Kind::kChessboard ? (board.cols - 1) * board.square / 2 : bw / 2,
                                     board.kind == BoardSpec::Kind::kChessboard ? (board.rows - 1) * board.square / 2 : bh / 2, 0);
  std::vector<geometry::Isometry3> poses;
  const double diag = std::hypot(bw, bh);
  for (int attempt = 0; attempt < 200000 && static_cast<int>(poses.size()) < n; ++attempt) {
    const int k = static_cast<int>(poses.size());
    // Spread targets over a 4 x 3 grid of image cells, then jitter inside the cell.
    const double gu = ((k % 4) + u01(rng)) / 4.0, gv = (((k / 4) % 3) + u01(rng)) / 3.0;
    const Eigen::Vector2d px(gu * camera.width, gv * camera.height);
    const auto ray = camera.Undistort(px);
    if (!ray) continue;
    // Board fills roughly a third to a half of the image width.
    const double fill = 0.3 + 0.25 * u01(rng);
    const double depth = diag * camera.fx / (fill * camera.width) * (0.8 + 0.2 * u01(rng));
    const Eigen::Vector3d axis(u01(rng) - 0.5, u01(rng) - 0.5, 0);
    const double tilt = (10 + 30 * u01(rng)) * M_PI / 180;
    Eigen::Matrix3d r = (Eigen::AngleAxisd(tilt, axis.normalized()) *
                         Eigen::AngleAxisd(2 * M_PI * u01(rng), Eigen::Vector3d::UnitZ()))
                            .toRotationMatrix();
    // OpenCV's ChArUco frame has y up on the printed board and z out of it: turn the board to
    // face the camera, or its markers would be seen mirrored.
    if (board.kind == BoardSpec::Kind::kCharuco) r = r * Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()).toRotationMatrix();
    geometry::Isometry3 t = geometry::Isometry3::Identity();
    t.linear() = r;
    t.translation() = Eigen::Vector3d(ray->x(), ray->y(), 1) * depth - r * board_centre;
    bool inside = true;
    for (const auto& p : outline) {
      const Eigen::Vector3d pc = t * p;
      const auto q = camera.Project(pc);
      if (!q || pc.z() < 0.2 || q->x() < 8 || q->y() < 8 || q->x() > camera.width - 9 || q->y() > camera.height - 9) {
        inside = false;
        break;
      }
    }
    if (inside) poses.push_back(t);
  }
  return poses;
}

void EmitRenderOptions(YAML::Emitter* out, const RenderOptions& r) {
  *out << YAML::Key << "supersample" << YAML::Value << r.supersample;
  *out << YAML::Key << "blur_sigma_px" << YAML::Value << r.blur_sigma_px;
  *out << YAML::Key << "noise_sigma" << YAML::Value << r.noise_sigma;
  *out << YAML::Key << "exposure" << YAML::Value << r.exposure_s;
  *out << YAML::Key << "exposure_samples" << YAML::Value << r.exposure_samples;
  *out << YAML::Key << "jpeg_quality" << YAML::Value << r.jpeg_quality;
  *out << YAML::Key << "gain" << YAML::Value << r.gain;
  *out << YAML::Key << "read_noise" << YAML::Value << r.read_noise;
  *out << YAML::Key << "full_well" << YAML::Value << r.full_well;
  *out << YAML::Key << "defocus_px" << YAML::Value << r.defocus_px;
  *out << YAML::Key << "vignetting" << YAML::Value << r.vignetting;
  *out << YAML::Key << "tag_scale" << YAML::Value << r.tag_scale;
  *out << YAML::Key << "tag_height_error" << YAML::Value << r.tag_height_error;
  *out << YAML::Key << "tag_tilt_deg" << YAML::Value << r.tag_tilt_deg;
  *out << YAML::Key << "survey_sigma" << YAML::Value << r.survey_sigma;
}

RenderOptions ReadRenderOptions(const YAML::Node& n, const std::string& path, RenderOptions r) {
  r.supersample = static_cast<int>(util::OptionalInteger(n, "supersample", r.supersample, 1, 16, path, ""));
  r.blur_sigma_px = util::OptionalNumber(n, "blur_sigma_px", r.blur_sigma_px, util::Within(0, 100, "px"), path, "");
  r.noise_sigma = util::OptionalNumber(n, "noise_sigma", r.noise_sigma, util::Within(0, 255, "grey levels"), path, "");
  using util::OptionalInteger;
  using util::OptionalNumber;
  using util::Within;
  r.exposure_s = OptionalNumber(n, "exposure", r.exposure_s, Within(0, 1, "s"), path, "");
  r.exposure_samples = static_cast<int>(OptionalInteger(n, "exposure_samples", r.exposure_samples, 0, 256, path, ""));
  r.jpeg_quality = static_cast<int>(OptionalInteger(n, "jpeg_quality", r.jpeg_quality, 0, 100, path, ""));
  r.gain = OptionalNumber(n, "gain", r.gain, Within(0, 64, "(0: no gain noise, else 1..64)"), path, "");
  if (r.gain > 0 && r.gain < 1) throw util::ConfigError(path, "gain", "expected 0 (no gain noise) or 1..64, got " + util::FormatNumber(r.gain));
  r.read_noise = OptionalNumber(n, "read_noise", r.read_noise, Within(0, 50, "grey levels"), path, "");
  r.full_well = OptionalNumber(n, "full_well", r.full_well, Within(100, 1e6, "electrons"), path, "");
  r.defocus_px = OptionalNumber(n, "defocus_px", r.defocus_px, Within(0, 20, "px"), path, "");
  r.vignetting = OptionalNumber(n, "vignetting", r.vignetting, Within(0, 1, ""), path, "");
  r.tag_scale = OptionalNumber(n, "tag_scale", r.tag_scale, Within(0.5, 2, ""), path, "");
  r.tag_height_error = OptionalNumber(n, "tag_height_error", r.tag_height_error, Within(-0.5, 0.5, "m"), path, "");
  r.tag_tilt_deg = OptionalNumber(n, "tag_tilt_deg", r.tag_tilt_deg, Within(-30, 30, "degrees"), path, "");
  r.survey_sigma = OptionalNumber(n, "survey_sigma", r.survey_sigma, Within(0, 0.1, "m"), path, "");
  return r;
}

void EmitBumps(YAML::Emitter* out, const std::vector<CameraBump>& bumps, bool world) {
  if (bumps.empty()) return;
  *out << YAML::Key << "bumps" << YAML::Value << YAML::BeginSeq;
  for (const auto& b : bumps) {
    *out << YAML::Flow << YAML::BeginMap << YAML::Key << "t" << YAML::Value << b.t_s;
    if (world) *out << YAML::Key << "zone" << YAML::Value << b.zone;
    const std::pair<const char*, double> keys[] = {{"dx", b.dx},         {"dy", b.dy},           {"dz", b.dz},
                                                   {"droll", b.droll_deg}, {"dpitch", b.dpitch_deg}, {"dyaw", b.dyaw_deg}};
    for (const auto& [key, value] : keys) {
      if (value != 0) *out << YAML::Key << key << YAML::Value << value;
    }
    *out << YAML::EndMap;
  }
  *out << YAML::EndSeq;
}

std::vector<CameraBump> ReadBumps(const YAML::Node& n, const std::string& path, bool world) {
  std::vector<CameraBump> bumps;
  if (!n.IsMap() || !n["bumps"]) return bumps;
  const YAML::Node list = n["bumps"];
  if (!list.IsSequence()) throw util::ConfigError(path, "bumps", "expected a list of {t, dx, dy, dz, droll, dpitch, dyaw}");
  for (size_t i = 0; i < list.size(); ++i) {
    const std::string at = "bumps[" + std::to_string(i) + "]";
    const YAML::Node e = list[i];
    if (!e.IsMap()) throw util::ConfigError(path, at, "expected a map {t: s, dx: m, ..., dyaw: degrees}");
    if (world) {
      util::CheckKeys(e, {"t", "zone", "dx", "dy", "dz", "droll", "dpitch", "dyaw"}, path, at);
    } else {
      util::CheckKeys(e, {"t", "dx", "dy", "dz", "droll", "dpitch", "dyaw"}, path, at);
    }
    CameraBump b;
    b.t_s = util::RequireNumber(e, "t", util::Within(0, 1e7, "s"), path, at);
    if (world) b.zone = util::RequireName(e, "zone", 64, path, at);
    const util::Range shift = util::Within(-10, 10, "m"), turn = util::Within(-180, 180, "degrees");
    b.dx = util::OptionalNumber(e, "dx", 0.0, shift, path, at);
    b.dy = util::OptionalNumber(e, "dy", 0.0, shift, path, at);
    b.dz = util::OptionalNumber(e, "dz", 0.0, shift, path, at);
    b.droll_deg = util::OptionalNumber(e, "droll", 0.0, turn, path, at);
    b.dpitch_deg = util::OptionalNumber(e, "dpitch", 0.0, turn, path, at);
    b.dyaw_deg = util::OptionalNumber(e, "dyaw", 0.0, turn, path, at);
    if (bumps.size() >= 10000) throw util::ConfigError(path, "bumps", "at most 10000 bumps");
    bumps.push_back(b);
  }
  return bumps;
}

template <class O>
void ReadSharedSimKeys(const YAML::Node& n, const std::string& path, O* o) {
  using util::OptionalInteger;
  using util::OptionalNumber;
  o->floor_tag_size = OptionalNumber(n, "floor_tag_size", o->floor_tag_size, util::Positive(field::kMaxTagSize, "m"), path, "");
  o->robot_tag_size = OptionalNumber(n, "robot_tag_size", o->robot_tag_size, util::Positive(field::kMaxTagSize, "m"), path, "");
  o->robots = static_cast<int>(OptionalInteger(n, "robots", o->robots, 0, 20, path, ""));
  o->max_speed = OptionalNumber(n, "max_speed", o->max_speed, util::Within(0, kMaxSimSpeed, "m/s"), path, "");
  o->fps = OptionalNumber(n, "fps", o->fps, util::Positive(kMaxSimFps, "Hz"), path, "");
  o->seed = static_cast<uint32_t>(OptionalInteger(n, "seed", o->seed, 0, 4294967295LL, path, ""));
  o->readout_time_s = OptionalNumber(n, "readout_time", o->readout_time_s, util::Within(0, 1, "s"), path, "");
  o->render = ReadRenderOptions(n, path, o->render);
}
template void ReadSharedSimKeys<ZoneSceneOptions>(const YAML::Node&, const std::string&, ZoneSceneOptions*);
template void ReadSharedSimKeys<WorldOptions>(const YAML::Node&, const std::string&, WorldOptions*);

void SaveSceneOptions(const std::string& path, const ZoneSceneOptions& o) {
  YAML::Emitter out;
  out << YAML::Precision(17) << YAML::BeginMap;
  out << YAML::Key << "width" << YAML::Value << o.width << YAML::Key << "height" << YAML::Value << o.height;
  out << YAML::Key << "model" << YAML::Value << geometry::ToString(o.model);
  out << YAML::Key << "hfov_deg" << YAML::Value << o.hfov_deg;
  out << YAML::Key << "camera_height" << YAML::Value << o.camera_height;
  out << YAML::Key << "tilt_deg" << YAML::Value << o.tilt_deg;
  out << YAML::Key << "floor_tag_size" << YAML::Value << o.floor_tag_size;
  out << YAML::Key << "robot_tag_size" << YAML::Value << o.robot_tag_size;
  out << YAML::Key << "robots" << YAML::Value << o.robots;
  out << YAML::Key << "max_speed" << YAML::Value << o.max_speed;
  out << YAML::Key << "fps" << YAML::Value << o.fps;
  out << YAML::Key << "seed" << YAML::Value << o.seed;
  out << YAML::Key << "readout_time" << YAML::Value << o.readout_time_s;
  EmitRenderOptions(&out, o.render);
  EmitBumps(&out, o.bumps, false);
  out << YAML::EndMap;
  std::ofstream file(path);
  if (!file) throw util::ConfigError(path, "", "cannot open for writing");
  file << "# birdseye simulated zone scene (birdseye-sim zone)\n" << out.c_str() << "\n";
}

ZoneSceneOptions LoadSceneOptions(const std::string& path) {
  const YAML::Node n = util::LoadYamlFile(path);
  util::CheckKeys(n, {"width", "height", "model", "hfov_deg", "camera_height", "tilt_deg", "floor_tag_size", "robot_tag_size", "robots",
                      "max_speed", "fps", "seed", "supersample", "blur_sigma_px", "noise_sigma", "bumps", "readout_time", "exposure",
                      "exposure_samples", "jpeg_quality", "gain", "read_noise", "full_well", "defocus_px", "vignetting", "tag_scale",
                      "tag_height_error", "tag_tilt_deg", "survey_sigma"},
                  path, "");
  ZoneSceneOptions o;
  using util::OptionalInteger;
  using util::OptionalNumber;
  using util::Range;
  o.width = static_cast<int>(OptionalInteger(n, "width", o.width, 64, kMaxSimImageSide, path, ""));
  o.height = static_cast<int>(OptionalInteger(n, "height", o.height, 64, kMaxSimImageSide, path, ""));
  const std::string model = util::Optional<std::string>(n, "model", "pinhole", path, "");
  const auto m = geometry::ParseLensModel(model);
  if (!m) throw util::ConfigError(path, "model", "unknown lens model '" + model + "', expected pinhole or fisheye");
  o.model = *m;
  Range hfov = util::Within(10, 170, "degrees");
  hfov.lo_open = hfov.hi_open = true;
  o.hfov_deg = OptionalNumber(n, "hfov_deg", o.hfov_deg, hfov, path, "");
  Range height = util::Within(0.5, kMaxSimCameraHeight, "m");
  height.lo_open = true;
  o.camera_height = OptionalNumber(n, "camera_height", o.camera_height, height, path, "");
  Range tilt = util::Within(-90, 90, "degrees");
  tilt.lo_open = tilt.hi_open = true;
  o.tilt_deg = OptionalNumber(n, "tilt_deg", o.tilt_deg, tilt, path, "");
  ReadSharedSimKeys(n, path, &o);
  o.bumps = ReadBumps(n, path, false);
  std::string why;
  if (!o.Check(&why)) throw util::ConfigError(path, "", why);
  return o;
}

}  // namespace birdseye::sim
