#include "sim/renderer.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <random>

#include <opencv2/aruco/charuco.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/vision/tag_detector.h"
#include "core/util/config_error.h"

namespace birdseye::sim {

bool RenderOptions::Check(std::string* why) const {
  auto fail = [why](const std::string& reason) { return util::Reject(why, reason); };
  if (supersample < 1 || supersample > 16) return fail("--supersample (supersample) must be within 1..16, got " + std::to_string(supersample));
  if (!(blur_sigma_px >= 0)) return fail("--blur (blur_sigma_px) must not be negative, px");
  if (!(noise_sigma >= 0)) return fail("--noise (noise_sigma) must not be negative, grey levels");
  if (!(black >= 0 && black < white && white <= 255)) return fail("render black and white grey levels must satisfy 0 <= black < white <= 255");
  const auto got = [](double v) { return ", got " + util::FormatNumber(v); };
  if (!(exposure_s >= 0 && exposure_s <= 1)) return fail("--exposure (exposure) must be within [0, 1] s" + got(exposure_s));
  if (exposure_samples < 0 || exposure_samples > 256) {
    return fail("--exposure-samples (exposure_samples) must be within 0..256 (0: auto), got " + std::to_string(exposure_samples));
  }
  if (jpeg_quality < 0 || jpeg_quality > 100) {
    return fail("--jpeg (jpeg_quality) must be within 0..100 (0: lossless), got " + std::to_string(jpeg_quality));
  }
  if (!(gain == 0 || (gain >= 1 && gain <= 64))) return fail("--gain (gain) must be 0 (no gain noise) or within [1, 64]" + got(gain));
  if (!(read_noise >= 0 && read_noise <= 50)) return fail("--read-noise (read_noise) must be within [0, 50] grey levels" + got(read_noise));
  if (!(full_well >= 100 && full_well <= 1e6)) return fail("--full-well (full_well) must be within [100, 1e6] electrons" + got(full_well));
  if (!(defocus_px >= 0 && defocus_px <= 20)) return fail("--defocus (defocus_px) must be within [0, 20] px" + got(defocus_px));
  if (!(vignetting >= 0 && vignetting <= 1)) return fail("--vignetting (vignetting) must be within [0, 1]" + got(vignetting));
  if (!(tag_scale >= 0.5 && tag_scale <= 2)) return fail("--tag-scale (tag_scale) must be within [0.5, 2]" + got(tag_scale));
  if (!(std::abs(tag_height_error) <= 0.5)) {
    return fail("--tag-height-error (tag_height_error) must be within [-0.5, 0.5] m" + got(tag_height_error));
  }
  if (!(std::abs(tag_tilt_deg) <= 30)) return fail("--tag-tilt (tag_tilt_deg) must be within [-30, 30] degrees" + got(tag_tilt_deg));
  if (!(survey_sigma >= 0 && survey_sigma <= 0.1)) return fail("--survey-sigma (survey_sigma) must be within [0, 0.1] m" + got(survey_sigma));
  return true;
}

RayMap::RayMap(const geometry::CameraModel& camera)
    : camera_(camera), w_(camera.width), h_(camera.height) {
  rays_.resize(static_cast<size_t>(w_ + 1) * (h_ + 1));
  valid_.resize(rays_.size());
  cv::parallel_for_(cv::Range(0, h_ + 1), [&](const cv::Range& range) {
    for (int j = range.start; j < range.end; ++j) {
      for (int i = 0; i <= w_; ++i) {
        const auto n = camera_.Undistort({i - 0.5, j - 0.5});
        const size_t k = static_cast<size_t>(j) * (w_ + 1) + i;
        valid_[k] = n.has_value();
        rays_[k] = n ? Eigen::Vector2f(n->x(), n->y()) : Eigen::Vector2f(0, 0);
      }
    }
  });
}

bool RayMap::At(double u, double v, Eigen::Vector2d* normalized) const {
  // Grid node (i, j) sits at pixel position (i - 0.5, j - 0.5).
  const double gu = u + 0.5, gv = v + 0.5;
  int i = static_cast<int>(std::floor(gu)), j = static_cast<int>(std::floor(gv));
  if (i < 0 || j < 0 || i > w_ || j > h_) return false;
  i = std::min(i, w_ - 1);
  j = std::min(j, h_ - 1);
  const double fu = gu - i, fv = gv - j;
  const size_t k00 = static_cast<size_t>(j) * (w_ + 1) + i, k10 = k00 + 1, k01 = k00 + w_ + 1, k11 = k01 + 1;
  if (!valid_[k00] || !valid_[k10] || !valid_[k01] || !valid_[k11]) return false;
  const Eigen::Vector2d r = (1 - fv) * ((1 - fu) * rays_[k00].cast<double>() + fu * rays_[k10].cast<double>()) +
                            fv * ((1 - fu) * rays_[k01].cast<double>() + fu * rays_[k11].cast<double>());
  *normalized = r;
  return true;
}

void Integrate(const RayMap& rays, const geometry::Isometry3& scene_from_camera, const Shader& shade,
               int supersample, cv::Rect roi, cv::Mat* image) {
  IntegrateRows(rays, scene_from_camera, [&shade](int, const Eigen::Vector3d& o, const Eigen::Vector3d& d) { return shade(o, d); },
                supersample, roi, image);
}

void IntegrateRows(const RayMap& rays, const geometry::Isometry3& scene_from_camera, const RowShader& shade,
                   int supersample, cv::Rect roi, cv::Mat* image) {
  const int w = rays.camera().width, h = rays.camera().height;
  if (image->empty()) *image = cv::Mat(h, w, CV_32F, cv::Scalar(0));
  if (roi.empty()) roi = cv::Rect(0, 0, w, h);
  roi &= cv::Rect(0, 0, w, h);
  if (roi.empty()) return;
  const Eigen::Vector3d origin = scene_from_camera.translation();
  const Eigen::Matrix3d rot = scene_from_camera.linear();
  const double inv = 1.0 / supersample;
  cv::parallel_for_(cv::Range(roi.y, roi.y + roi.height), [&](const cv::Range& range) {
    for (int v = range.start; v < range.end; ++v) {
      float* row = image->ptr<float>(v);
      for (int u = roi.x; u < roi.x + roi.width; ++u) {
        double sum = 0;
        int count = 0;
        for (int b = 0; b < supersample; ++b) {
          for (int a = 0; a < supersample; ++a) {
            Eigen::Vector2d n;
            if (!rays.At(u - 0.5 + (a + 0.5) * inv, v - 0.5 + (b + 0.5) * inv, &n)) continue;
            sum += shade(v, origin, rot * Eigen::Vector3d(n.x(), n.y(), 1));
            ++count;
          }
        }
        row[u] = count ? static_cast<float>(sum / count) : 0.f;
      }
    }
  });
}

namespace {

// Unit normals drawn once (seeded), read from a per-frame offset and stride: as random per
// pixel as a camera needs, ~1 ns a pixel.
const std::vector<float>& UnitNormals() {
  static const std::vector<float> table = [] {
    std::mt19937_64 rng(12345);
    std::normal_distribution<float> unit(0.f, 1.f);
    std::vector<float> t(1 << 20);
    for (auto& v : t) v = unit(rng);
    return t;
  }();
  return table;
}

// A walk through UnitNormals from a seeded start with an odd stride (it visits every entry
// before repeating).
struct NormalWalk {
  explicit NormalWalk(uint64_t seed) {
    std::mt19937_64 rng(seed);
    k = rng() & mask;
    stride = (rng() & mask) | 1;
  }
  float Next() {
    const float value = UnitNormals()[k];
    k = (k + stride) & mask;
    return value;
  }
  const size_t mask = (1 << 20) - 1;
  size_t k = 0, stride = 1;
};

// A uniform disc of `radius` px, each tap weighted by the part of its pixel inside the disc
// (8 x 8 samples), summing to 1.
cv::Mat DiscKernel(double radius) {
  const int half = static_cast<int>(std::ceil(radius));
  cv::Mat k(2 * half + 1, 2 * half + 1, CV_32F, cv::Scalar(0));
  for (int y = -half; y <= half; ++y) {
    for (int x = -half; x <= half; ++x) {
      int inside = 0;
      for (int b = 0; b < 8; ++b) {
        for (int a = 0; a < 8; ++a) {
          const double px = x - 0.5 + (a + 0.5) / 8, py = y - 0.5 + (b + 0.5) / 8;
          inside += px * px + py * py <= radius * radius;
        }
      }
      k.at<float>(y + half, x + half) = inside / 64.f;
    }
  }
  return k / cv::sum(k)[0];
}

}  // namespace

cv::Mat Finish(const cv::Mat& radiance, const RenderOptions& options, uint64_t frame_index, const RayMap* rays) {
  cv::Mat img = radiance.clone();
  if (options.vignetting > 0 && rays) {
    // cos^4 of the angle between the pixel centre's ray and the optical axis.
    const float strength = static_cast<float>(options.vignetting);
    cv::parallel_for_(cv::Range(0, img.rows), [&](const cv::Range& range) {
      for (int v = range.start; v < range.end; ++v) {
        float* row = img.ptr<float>(v);
        for (int u = 0; u < img.cols; ++u) {
          Eigen::Vector2d n;
          if (!rays->At(u, v, &n)) continue;
          const double cos2 = 1.0 / (1.0 + n.squaredNorm());
          row[u] *= 1.f - strength * static_cast<float>(1.0 - cos2 * cos2);
        }
      }
    });
  }
  if (options.defocus_px > 0) cv::filter2D(img, img, -1, DiscKernel(options.defocus_px), cv::Point(-1, -1), 0, cv::BORDER_REFLECT);
  if (options.blur_sigma_px > 0) cv::GaussianBlur(img, img, cv::Size(0, 0), options.blur_sigma_px);
  if (options.noise_sigma > 0) {
    NormalWalk walk(options.seed * 1000003ull + frame_index);
    const float sigma = static_cast<float>(options.noise_sigma);
    for (int v = 0; v < img.rows; ++v) {
      float* row = img.ptr<float>(v);
      for (int u = 0; u < img.cols; ++u) row[u] += sigma * walk.Next();
    }
  }
  if (options.gain > 0) {
    // Read noise amplified by the gain, and shot noise: level / gain electrons at gain g, each
    // worth gain x 255 / full_well grey levels.
    NormalWalk walk((options.seed * 1000003ull + frame_index) ^ 0x9e3779b97f4a7c15ull);
    const double read = options.gain * options.read_noise, per_level = options.gain * 255.0 / options.full_well;
    for (int v = 0; v < img.rows; ++v) {
      float* row = img.ptr<float>(v);
      for (int u = 0; u < img.cols; ++u) {
        const double sigma = std::sqrt(read * read + per_level * std::max(0.f, row[u]));
        row[u] += static_cast<float>(sigma) * walk.Next();
      }
    }
  }
  cv::Mat out;
  img.convertTo(out, CV_8U);  // rounds and saturates
  if (options.jpeg_quality > 0) {
    std::vector<uint8_t> bytes;
    cv::imencode(".jpg", out, bytes, {cv::IMWRITE_JPEG_QUALITY, options.jpeg_quality});
    out = cv::imdecode(bytes, cv::IMREAD_GRAYSCALE);
  }
  return out;
}

namespace {

// Grey level of a tag pattern (10 x 10 cells, black square in cells 1..8) at tag-local (u, v):
// origin at the black square's lower-left corner, v up. Negative when outside the pattern.
double PatternAt(const cv::Mat& pattern, double size, double u, double v, double black, double white) {
  const double cell = size / vision::TagBlackCells();
  const int col = static_cast<int>(std::floor(u / cell)) + 1;
  const int row = static_cast<int>(std::floor((size - v) / cell)) + 1;
  if (col < 0 || row < 0 || col >= pattern.cols || row >= pattern.rows) return -1;
  return pattern.at<uint8_t>(row, col) < 128 ? black : white;
}

// The layout's robot of that name, null when there is none.
const field::Robot* FindByName(const field::FieldLayout& layout, const std::string& name) {
  for (const auto& r : layout.robots) {
    if (r.name == name) return &r;
  }
  return nullptr;
}

}  // namespace

double ZoneRenderer::BodyRadius(const field::Robot& robot) {
  // The tag's white border (one cell) must fit on the top disc: half-diagonal of 10 cells.
  return std::max(robot.radius, 0.5 * robot.size * 10.0 / 8.0 * std::sqrt(2.0) * 1.05);
}

ZoneRenderer::ZoneRenderer(const geometry::CameraModel& camera,
                           const geometry::Isometry3& polygon_from_camera,
                           const field::FieldLayout& layout, const RenderOptions& options)
    : camera_(camera), polygon_from_camera_(polygon_from_camera), layout_(layout), options_(options),
      rays_(camera) {
  // The layout as drawn: the robots' tags as printed and mounted, the floor tags where they
  // really lie (the survey error seeded by survey_seed).
  for (auto& r : layout_.robots) {
    r.size *= options_.tag_scale;
    if (options_.tag_height_error != 0) r.height = std::max(1e-3, r.height + options_.tag_height_error);
  }
  if (options_.survey_sigma > 0) {
    std::mt19937_64 rng(options_.survey_seed * 7919ull + 17);
    std::normal_distribution<double> error(0, options_.survey_sigma);
    for (auto& t : layout_.floor_tags) {
      t.x += error(rng);
      t.y += error(rng);
    }
  }
  for (const auto& t : layout_.floor_tags) floor_patterns_.push_back(vision::TagPattern(t.id));
  for (const auto& r : layout_.robots) robot_patterns_.push_back(vision::TagPattern(r.tag));
  Integrate(rays_, polygon_from_camera_, [this](const Eigen::Vector3d& o, const Eigen::Vector3d& d) {
    return Shade(o, d, {});
  }, options_.supersample, {}, &background_);
}

double ZoneRenderer::ShadeFloor(double x, double y) const {
  for (size_t i = 0; i < layout_.floor_tags.size(); ++i) {
    const auto& t = layout_.floor_tags[i];
    const double c = std::cos(t.yaw), s = std::sin(t.yaw);
    const double u = c * (x - t.x) + s * (y - t.y), v = -s * (x - t.x) + c * (y - t.y);
    const double paper = t.size * 0.35;  // white paper around the tag
    if (u < -paper || v < -paper || u > t.size + paper || v > t.size + paper) continue;
    const double p = PatternAt(floor_patterns_[i], t.size, u, v, options_.black, options_.white);
    return p >= 0 ? p : options_.white;
  }
  // A smooth grey floor with mild texture: no edges that could pass for a tag.
  return 120 + 12 * std::sin(7.1 * x + 1.3) * std::cos(5.3 * y) + 6 * std::sin(23.0 * x + 31.0 * y);
}

double ZoneRenderer::Shade(const Eigen::Vector3d& o, const Eigen::Vector3d& d,
                           const std::vector<RobotState>& robots) const {
  double best_t = std::numeric_limits<double>::infinity();
  double value = 0;
  bool hit = false;
  for (const auto& state : robots) {
    const field::Robot* robot = nullptr;
    size_t index = 0;
    for (; index < layout_.robots.size(); ++index) {
      if (layout_.robots[index].name == state.name) {
        robot = &layout_.robots[index];
        break;
      }
    }
    if (!robot) continue;
    const double radius = BodyRadius(*robot), h = robot->height;
    // Top disc, tilted: the plane through the tag centre turned about the tag's x axis.
    if (options_.tag_tilt_deg != 0) {
      const double tilt = options_.tag_tilt_deg * M_PI / 180, c = std::cos(state.yaw), s = std::sin(state.yaw);
      const Eigen::Vector3d ex(c, s, 0), ey = std::cos(tilt) * Eigen::Vector3d(-s, c, 0) + std::sin(tilt) * Eigen::Vector3d::UnitZ();
      const Eigen::Vector3d normal = ex.cross(ey), centre(state.x, state.y, h);
      const double dn = d.dot(normal);
      if (std::abs(dn) > 1e-12) {
        const double t = (centre - o).dot(normal) / dn;
        const Eigen::Vector3d q = o + t * d - centre;
        const double lx = q.dot(ex), ly = q.dot(ey);
        if (t > 0 && t < best_t && lx * lx + ly * ly <= radius * radius) {
          const double pv = PatternAt(robot_patterns_[index], robot->size, lx + robot->size / 2, ly + robot->size / 2, options_.black,
                                      options_.white);
          best_t = t;
          value = pv >= 0 ? pv : options_.white;
          hit = true;
        }
      }
    } else if (std::abs(d.z()) > 1e-12) {
      const double t = (h - o.z()) / d.z();
      const Eigen::Vector3d p = o + t * d;
      const double dx = p.x() - state.x, dy = p.y() - state.y;
      if (t > 0 && t < best_t && dx * dx + dy * dy <= radius * radius) {
        const double c = std::cos(state.yaw), s = std::sin(state.yaw);
        const double lu = c * dx + s * dy + robot->size / 2, lv = -s * dx + c * dy + robot->size / 2;
        const double pv = PatternAt(robot_patterns_[index], robot->size, lu, lv, options_.black, options_.white);
        best_t = t;
        value = pv >= 0 ? pv : options_.white;
        hit = true;
      }
    }
    // Side wall: |o_xy + t d_xy - c| = radius, 0 <= z <= h.
    const double ox = o.x() - state.x, oy = o.y() - state.y;
    const double a = d.x() * d.x() + d.y() * d.y();
    const double b = 2 * (ox * d.x() + oy * d.y());
    const double cc = ox * ox + oy * oy - radius * radius;
    const double disc = b * b - 4 * a * cc;
    if (a > 1e-15 && disc >= 0) {
      const double t = (-b - std::sqrt(disc)) / (2 * a);
      const double z = o.z() + t * d.z();
      if (t > 0 && t < best_t && z >= 0 && z <= h) {
        best_t = t;
        value = 70;
        hit = true;
      }
    }
  }
  if (hit) return value;
  if (d.z() >= 0) return 0;
  const double t = -o.z() / d.z();
  return ShadeFloor(o.x() + t * d.x(), o.y() + t * d.y());
}

cv::Rect ZoneRenderer::RobotBox(const field::Robot& robot, const RobotState& state) const {
  // Bounding box of the robot's cylinder in the image, from points on its two rims (a tilted tag
  // reaches radius x sin(tilt) above the rim).
  const geometry::Isometry3 camera_from_polygon = polygon_from_camera_.inverse();
  const double radius = BodyRadius(robot) * 1.02;
  const double top = robot.height + radius * std::abs(std::sin(options_.tag_tilt_deg * M_PI / 180));
  double u0 = 1e9, v0 = 1e9, u1 = -1e9, v1 = -1e9;
  bool any = false;
  for (int k = 0; k < 64; ++k) {
    for (double z : {0.0, top}) {
      const double a = 2 * M_PI * k / 64;
      const auto p = camera_.Project(camera_from_polygon *
                                     Eigen::Vector3d(state.x + radius * std::cos(a), state.y + radius * std::sin(a), z));
      if (!p) continue;
      any = true;
      u0 = std::min(u0, p->x());
      v0 = std::min(v0, p->y());
      u1 = std::max(u1, p->x());
      v1 = std::max(v1, p->y());
    }
  }
  if (!any) return {};
  return cv::Rect(static_cast<int>(std::floor(u0)) - 3, static_cast<int>(std::floor(v0)) - 3, static_cast<int>(u1 - u0) + 8,
                  static_cast<int>(v1 - v0) + 8);
}

cv::Mat ZoneRenderer::Render(const std::vector<RobotState>& robots, uint64_t frame_index) const {
  return Render([&robots](double) { return robots; }, 0, frame_index);
}

int ZoneRenderer::ExposureSamples(const RobotsOverTime& robots, double t_s) const {
  if (!(options_.exposure_s > 0)) return 1;
  if (options_.exposure_samples > 0) return options_.exposure_samples;
  // Auto: the fastest tag corner's travel over the exposure in 0.1 px steps (its path sampled
  // at 8 instants, so a turn counts too).
  const geometry::Isometry3 camera_from_polygon = polygon_from_camera_.inverse();
  std::map<std::string, std::array<Eigen::Vector2d, 4>> last;
  double travel_px = 0;
  std::map<std::string, double> travelled;
  for (int k = 0; k <= 8; ++k) {
    for (const auto& state : robots(t_s + options_.exposure_s * k / 8)) {
      const field::Robot* robot = FindByName(layout_, state.name);
      if (!robot) continue;
      const double c = std::cos(state.yaw), s = std::sin(state.yaw);
      std::array<Eigen::Vector2d, 4> px;
      bool seen = true;
      const auto corners = field::TagCornersInTag(robot->size);
      for (int i = 0; i < 4; ++i) {
        const Eigen::Vector3d p(state.x + c * corners[i].x() - s * corners[i].y(), state.y + s * corners[i].x() + c * corners[i].y(),
                                robot->height);
        const auto q = camera_.Project(camera_from_polygon * p);
        if (!q) seen = false;
        px[i] = q ? *q : Eigen::Vector2d::Zero();
      }
      if (!seen) continue;
      if (const auto it = last.find(state.name); it != last.end()) {
        double step = 0;
        for (int i = 0; i < 4; ++i) step = std::max(step, (px[i] - it->second[i]).norm());
        travel_px = std::max(travel_px, travelled[state.name] += step);
      }
      last[state.name] = px;
    }
  }
  return std::clamp(static_cast<int>(std::ceil(travel_px / 0.1)), 1, 256);
}

cv::Mat ZoneRenderer::Render(const RobotsOverTime& robots, double t_s, uint64_t frame_index) const {
  cv::Mat radiance = background_.clone();
  const int h = camera_.height;
  const double readout = camera_.readout_time_s, exposure = options_.exposure_s;
  const int samples = ExposureSamples(robots, t_s);
  // The instants row v averages: its exposure's start, then `samples` midpoints across it.
  const auto instant = [&](int v, int k) {
    const double row_start = t_s + (readout > 0 && h > 1 ? readout * v / (h - 1) : 0.0);
    return exposure > 0 ? row_start + exposure * (k + 0.5) / samples : row_start;
  };
  // Where the robots can be seen at all: their boxes over the frame's whole time span.
  const double span = (readout > 0 ? readout : 0) + exposure;
  const int steps = span > 0 ? std::min(64, 1 + static_cast<int>(std::ceil(span / 0.002))) : 0;
  std::map<std::string, cv::Rect> boxes;
  std::vector<std::string> order;  // robots in the order of the first instant, as drawn before
  for (int k = 0; k <= steps; ++k) {
    for (const auto& state : robots(t_s + (steps ? span * k / steps : 0.0))) {
      const field::Robot* robot = FindByName(layout_, state.name);
      if (!robot) continue;
      const cv::Rect box = RobotBox(*robot, state);
      if (box.empty()) continue;
      auto [it, fresh] = boxes.emplace(state.name, box);
      if (fresh) {
        order.push_back(state.name);
      } else {
        it->second |= box;
      }
    }
  }
  if (boxes.empty()) return Finish(radiance, options_, frame_index, &rays_);
  cv::Rect rows;
  for (const auto& [name, box] : boxes) rows |= box;
  rows &= cv::Rect(0, 0, camera_.width, h);
  // The robots at each row's instants (one row stands for all without a readout time).
  const bool per_row = readout > 0;
  const int first = per_row ? std::max(0, rows.y) : 0, count = per_row ? std::max(0, rows.height) : 1;
  std::vector<std::vector<std::vector<RobotState>>> at(count);
  for (int r = 0; r < count; ++r) {
    at[r].reserve(samples);
    for (int k = 0; k < samples; ++k) at[r].push_back(robots(instant(first + r, k)));
  }
  const RowShader shade = [&](int v, const Eigen::Vector3d& o, const Eigen::Vector3d& d) {
    const auto& row = at[per_row ? v - first : 0];
    if (row.size() == 1) return Shade(o, d, row[0]);
    double sum = 0;
    for (const auto& states : row) sum += Shade(o, d, states);
    return sum / row.size();
  };
  for (const auto& name : order) {
    IntegrateRows(rays_, polygon_from_camera_, shade, options_.supersample, boxes[name], &radiance);
  }
  return Finish(radiance, options_, frame_index, &rays_);
}

cv::Mat RenderBoardView(const RayMap& rays, const geometry::Isometry3& camera_from_board,
                        const BoardSpec& board, const RenderOptions& options, uint64_t frame_index) {
  const geometry::Isometry3 board_from_camera = camera_from_board.inverse();
  cv::Mat texture;
  double tex_scale = 0;  // texture pixels per metre
  double width = 0, height = 0;
  if (board.kind == BoardSpec::Kind::kCharuco) {
    const auto dict = cv::aruco::getPredefinedDictionary(board.dictionary);
    const auto charuco = cv::aruco::CharucoBoard::create(board.cols, board.rows, static_cast<float>(board.square),
                                                         static_cast<float>(board.marker), dict);
    width = board.cols * board.square;
    height = board.rows * board.square;
    tex_scale = 20000;  // 0.05 mm per texture pixel
    charuco->draw(cv::Size(static_cast<int>(width * tex_scale), static_cast<int>(height * tex_scale)), texture, 0, 1);
  }
  const double white = options.white, black = options.black, sq = board.square;
  const Shader shade = [&](const Eigen::Vector3d& o, const Eigen::Vector3d& d) -> double {
    if (std::abs(d.z()) < 1e-12) return 90;
    const double t = -o.z() / d.z();
    if (t <= 0) return 90;
    const double bx = o.x() + t * d.x(), by = o.y() + t * d.y();
    if (board.kind == BoardSpec::Kind::kChessboard) {
      // Inner corner (i, j) at (i * sq, j * sq); squares span -sq .. cols * sq.
      const double margin = 0.6 * sq;
      if (bx < -sq - margin || by < -sq - margin || bx > board.cols * sq + margin || by > board.rows * sq + margin) {
        return 90 + 10 * std::sin(40 * bx);
      }
      if (bx < -sq || by < -sq || bx > board.cols * sq || by > board.rows * sq) return white;
      const int i = static_cast<int>(std::floor(bx / sq)), j = static_cast<int>(std::floor(by / sq));
      return ((i + j) & 1) ? white : black;
    }
    // ChArUco: OpenCV draws the board with its y axis up, image rows down.
    const double margin = 0.5 * sq;
    if (bx < -margin || by < -margin || bx > width + margin || by > height + margin) return 90 + 10 * std::sin(40 * bx);
    const int px = static_cast<int>(std::floor(bx * tex_scale));
    const int py = static_cast<int>(std::floor((height - by) * tex_scale));
    if (px < 0 || py < 0 || px >= texture.cols || py >= texture.rows) return white;
    return texture.at<uint8_t>(py, px) < 128 ? black : white;
  };
  cv::Mat radiance;
  Integrate(rays, board_from_camera, shade, options.supersample, {}, &radiance);
  return Finish(radiance, options, frame_index);
}

}  // namespace birdseye::sim
