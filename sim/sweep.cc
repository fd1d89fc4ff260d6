#include "sim/sweep.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <sstream>

#include "core/report/table.h"
#include "sim/scene.h"
#include "core/util/config_error.h"

namespace birdseye::sim {

bool SweepOptions::Check(std::string* why) const {
  auto fail = [why](const std::string& reason) { return util::Reject(why, reason); };
  if (resolutions.empty()) return fail("--resolutions: give at least one WIDTHxHEIGHT");
  if (tag_sizes.empty()) return fail("--tags: give at least one tag size");
  for (const auto& [w, h] : resolutions) {
    if (w < 64 || h < 64 || w > 8192 || h > 8192) {
      return fail("--resolutions must be within 64..8192 px, got " + std::to_string(w) + "x" + std::to_string(h));
    }
  }
  for (double t : tag_sizes) {
    if (!(t > 0.005 && t < 1)) return fail("--tags must be within (0.005, 1) m");
  }
  if (!(error_tag_size > 0.005 && error_tag_size < 1)) return fail("--error-tag must be within (0.005, 1) m");
  if (!(camera_height > 0.3)) return fail("--camera-height must exceed 0.3 m");
  if (!(hfov_deg > 5 && hfov_deg < 200)) return fail("--hfov must be within (5, 200) degrees");
  if (!(std::abs(tilt_deg) < 90)) return fail("--tilt must be within (-90, 90) degrees");
  if (robots < 1) return fail("--robots must be at least 1");
  if (frames < 1) return fail("--frames must be at least 1");
  if (!(max_speed >= 0)) return fail("max_speed must not be negative, m/s");
  if (!render.Check(why)) return false;
  if (!pipeline.Check(why)) return false;
  return true;
}

const SweepCell* SweepResult::Find(int width, int height, double tag) const {
  for (const auto& c : cells) {
    if (c.width == width && c.height == height && std::abs(c.tag_size - tag) < 1e-9) return &c;
  }
  return nullptr;
}

namespace {
vision::Zone TrueZone(const ZoneScene& scene) {
  vision::Zone z;
  z.name = "sweep";
  z.camera = scene.camera;
  z.polygon_from_camera = scene.polygon_from_camera;
  return z;
}

// Shortest projected edge of a robot's tag, px (0 when a corner does not project).
// True when another robot's body hides some of this robot's tag (corners and centre, with its
// white border) from the camera, or the bodies overlap: such poses say nothing about pixels.
bool Occluded(const ZoneScene& scene, const std::vector<RobotState>& robots, const RobotState& st) {
  auto find = [&](const std::string& name) -> const field::Robot* {
    for (const auto& r : scene.layout.robots) {
      if (r.name == name) return &r;
    }
    return nullptr;
  };
  const field::Robot* me = find(st.name);
  if (!me) return true;
  const Eigen::Vector3d eye = scene.polygon_from_camera.translation();
  const double c = std::cos(st.yaw), s = std::sin(st.yaw), h = 0.5 * me->size * 10.0 / 8.0;
  const double pts[5][2] = {{0, 0}, {-h, -h}, {h, -h}, {h, h}, {-h, h}};
  for (const auto& other : robots) {
    if (other.name == st.name) continue;
    const field::Robot* r = find(other.name);
    if (!r) continue;
    const double radius = ZoneRenderer::BodyRadius(*r);
    if (std::hypot(other.x - st.x, other.y - st.y) < radius + ZoneRenderer::BodyRadius(*me)) return true;
    for (const auto& q : pts) {
      const Eigen::Vector3d p(st.x + c * q[0] - s * q[1], st.y + s * q[0] + c * q[1], me->height);
      for (int k = 1; k < 100; ++k) {  // along the ray from the tag point to the camera
        const Eigen::Vector3d x = p + (eye - p) * (k / 100.0);
        if (x.z() <= r->height && std::hypot(x.x() - other.x, x.y() - other.y) <= radius) return true;
      }
    }
  }
  return false;
}

double EdgePx(const ZoneScene& scene, const RobotState& st) {
  const field::Robot* robot = nullptr;
  for (const auto& r : scene.layout.robots) {
    if (r.name == st.name) robot = &r;
  }
  if (!robot) return 0;
  const auto camera_from_polygon = scene.polygon_from_camera.inverse();
  const double c = std::cos(st.yaw), s = std::sin(st.yaw);
  std::vector<Eigen::Vector2d> px;
  for (const auto& k : field::TagCornersInTag(robot->size)) {
    const Eigen::Vector3d p(st.x + c * k.x() - s * k.y(), st.y + s * k.x() + c * k.y(), robot->height);
    const auto q = scene.camera.Project(camera_from_polygon * p);
    if (!q) return 0;
    px.push_back(*q);
  }
  double shortest = 1e300;
  for (int i = 0; i < 4; ++i) shortest = std::min(shortest, (px[i] - px[(i + 1) % 4]).norm());
  return shortest;
}
}  // namespace

SweepResult RunSweep(const SweepOptions& o, const std::function<void(int, int)>& progress) {
  SweepResult out;
  out.options = o;
  std::vector<double> tags = o.tag_sizes;
  if (std::find_if(tags.begin(), tags.end(), [&](double t) { return std::abs(t - o.error_tag_size) < 1e-9; }) == tags.end()) {
    tags.push_back(o.error_tag_size);
  }
  const int total = static_cast<int>(o.resolutions.size() * tags.size());
  int done = 0;
  for (const auto& [w, h] : o.resolutions) {
    for (double tag : tags) {
      ZoneSceneOptions so;
      so.width = w;
      so.height = h;
      so.model = o.model;
      so.hfov_deg = o.hfov_deg;
      so.camera_height = o.camera_height;
      so.tilt_deg = o.tilt_deg;
      so.robot_tag_size = tag;
      so.robots = o.robots;
      so.max_speed = o.max_speed;
      so.seed = o.seed;
      so.render = o.render;
      const ZoneScene scene = MakeZoneScene(so);
      const ZoneRenderer renderer(scene.camera, scene.polygon_from_camera, scene.layout, scene.options.render);
      pipeline::ZonePipeline pipe(TrueZone(scene), scene.layout, o.pipeline);
      SweepCell cell;
      cell.width = w;
      cell.height = h;
      cell.tag_size = tag;
      cell.min_edge_px = 1e300;
      for (int f = 0; f < o.frames; ++f) {
        const double t = 1.7 * f;  // robots well apart from one frame to the next
        const auto robots = RobotsAt(scene, t);
        pipeline::Frame frame;
        frame.gray = renderer.Render(robots, f);
        frame.seq = f;
        const auto result = pipe.Feed(frame);
        for (const auto& truth : robots) {
          if (!TagInView(scene, truth)) continue;
          if (Occluded(scene, robots, truth)) {
            ++cell.occluded;
            continue;
          }
          SweepTrial trial{w, h, tag, EdgePx(scene, truth), false, 0, 0};
          for (const auto& d : result.robots) {
            if (d.robot != truth.name) continue;
            trial.detected = true;
            trial.error_x = d.pose.x - truth.x;
            trial.error_y = d.pose.y - truth.y;
          }
          ++cell.trials;
          cell.min_edge_px = std::min(cell.min_edge_px, trial.edge_px);
          cell.mean_edge_px += trial.edge_px;
          if (trial.detected) {
            ++cell.detected;
            cell.mean_abs_x += std::abs(trial.error_x);
            cell.mean_abs_y += std::abs(trial.error_y);
            cell.mean_error += std::hypot(trial.error_x, trial.error_y);
          }
          out.trials.push_back(trial);
        }
      }
      if (cell.detected) {
        cell.mean_abs_x /= cell.detected, cell.mean_abs_y /= cell.detected, cell.mean_error /= cell.detected;
      }
      if (cell.trials) {
        cell.mean_edge_px /= cell.trials;
      } else {
        cell.min_edge_px = 0;
      }
      out.cells.push_back(cell);
      if (progress) progress(++done, total);
    }
  }
  return out;
}

std::vector<EdgeBin> BinByEdge(const std::vector<SweepTrial>& trials, double bin_px) {
  std::map<int, EdgeBin> bins;
  for (const auto& t : trials) {
    const int k = static_cast<int>(std::floor(t.edge_px / bin_px));
    auto& b = bins[k];
    b.edge_px = (k + 0.5) * bin_px;
    ++b.trials;
    if (t.detected) {
      ++b.detected;
      b.mean_error += std::hypot(t.error_x, t.error_y);
    }
  }
  std::vector<EdgeBin> out;
  for (auto& [_, b] : bins) {
    if (b.detected) b.mean_error /= b.detected;
    out.push_back(b);
  }
  return out;
}

double PublishedErrorX(int w, int h) {
  static const std::map<std::pair<int, int>, double> t = {{{3840, 2160}, 0.0043}, {{3200, 1800}, 0.0046}, {{2560, 1440}, 0.0050},
                                                          {{1920, 1080}, 0.0047}, {{1366, 768}, 0.0049},  {{1280, 720}, 0.0047},
                                                          {{1024, 576}, 0.0045}};
  const auto it = t.find({w, h});
  return it == t.end() ? -1 : it->second;
}

double PublishedErrorY(int w, int h) {
  static const std::map<std::pair<int, int>, double> t = {{{3840, 2160}, 0.0137}, {{3200, 1800}, 0.0150}, {{2560, 1440}, 0.0152},
                                                          {{1920, 1080}, 0.0149}, {{1366, 768}, 0.0157},  {{1280, 720}, 0.0155},
                                                          {{1024, 576}, 0.0158}};
  const auto it = t.find({w, h});
  return it == t.end() ? -1 : it->second;
}

double PublishedDetection(int w, int h, double tag) {
  static const double sizes[5] = {0.16, 0.13, 0.09, 0.065, 0.055};
  static const std::map<std::pair<int, int>, std::array<double, 5>> t = {
      {{3840, 2160}, {1, 1, 1, 1, 0.85}},          {{3200, 1800}, {1, 1, 1, 1, 0.85}},
      {{2560, 1440}, {1, 1, 1, 1, 0.85}},          {{1920, 1080}, {1, 1, 1, 0.81, 0.74}},
      {{1366, 768}, {1, 0.928, 0.8, 0.68, 0.53}},  {{1280, 720}, {1, 0.856, 0.768, 0.616, 0.45}},
      {{1024, 576}, {1, 0.8, 0.632, 0.42, 0.36}}};
  const auto it = t.find({w, h});
  if (it == t.end()) return -1;
  for (int k = 0; k < 5; ++k) {
    if (std::abs(sizes[k] - tag) < 1e-9) return it->second[k];
  }
  return -1;
}

std::string SweepMarkdown(const SweepResult& r) {
  std::ostringstream s;
  char row[256];
  const auto& o = r.options;
  std::snprintf(row, sizeof(row), "Simulated camera: %s, %.0f deg horizontal field of view, %.2f m above the floor, tilt %.0f deg; "
                "%d robots x %d frames per cell; blur %.1f px, noise %.1f levels, detector decimate %.1f.\n\n",
                o.model == geometry::LensModel::kFisheye ? "fisheye" : "pinhole", o.hfov_deg, o.camera_height, o.tilt_deg, o.robots,
                o.frames, o.render.blur_sigma_px, o.render.noise_sigma, o.pipeline.detector.decimate);
  s << row;
  std::snprintf(row, sizeof(row), "Table II: position error vs resolution (tag %.1f cm; mean |error| per axis, m)\n\n", 100 * o.error_tag_size);
  s << row;
  report::Table errors({{"resolution"}, {"x, m", "%.6f"}, {"y, m", "%.6f"}, {"birdseye mean error, mm", "%.3f"}, {"detected"},
                        {"published x, m"}, {"published y, m"}});
  for (const auto& [w, h] : o.resolutions) {
    const auto* c = r.Find(w, h, o.error_tag_size);
    if (!c) continue;
    const double px = PublishedErrorX(w, h), py = PublishedErrorY(w, h);
    const std::string pub_x = px < 0 ? "-" : std::to_string(px).substr(0, 6), pub_y = py < 0 ? "-" : std::to_string(py).substr(0, 6);
    const std::string resolution = std::to_string(w) + "x" + std::to_string(h);
    if (c->detected) {
      errors.AddRow({resolution, c->mean_abs_x, c->mean_abs_y, 1000 * c->mean_error, report::Format("%d/%d", c->detected, c->trials),
                     pub_x, pub_y});
    } else {
      errors.AddRow({resolution, "-", "-", "-", report::Format("0/%d", c->trials), pub_x, pub_y});
    }
  }
  s << errors.ToMarkdown();
  s << "\nTable III: detection probability vs tag size and resolution (birdseye / published)\n\n";
  std::vector<report::Column> columns = {{"resolution"}};
  for (double t : o.tag_sizes) columns.push_back({report::Format("%.1f cm", 100 * t)});
  report::Table detection(columns);
  for (const auto& [w, h] : o.resolutions) {
    std::vector<report::Cell> cells = {std::to_string(w) + "x" + std::to_string(h)};
    for (double t : o.tag_sizes) {
      const auto* c = r.Find(w, h, t);
      const double p = PublishedDetection(w, h, t);
      if (!c || c->trials == 0) {
        cells.push_back("-");
      } else if (p < 0) {
        cells.push_back(report::Format("%.3f (%.0f px) / -", c->Probability(), c->min_edge_px));
      } else {
        cells.push_back(report::Format("%.3f (%.0f px) / %.3f", c->Probability(), c->min_edge_px, p));
      }
    }
    detection.AddRow(cells);
  }
  s << detection.ToMarkdown();
  int occluded = 0, trials = 0;
  for (const auto& c : r.cells) occluded += c.occluded, trials += c.trials;
  std::snprintf(row, sizeof(row), "\n(px: the shortest projected tag edge over the trials of the cell. %d trials; %d poses where "
                "another robot hid or touched the tag were left out.)\n", trials, occluded);
  s << row;
  return s.str();
}

std::string SweepCellsCsv(const SweepResult& r) {
  report::Table t({{"width"}, {"height"}, {"tag_size_m"}, {"trials"}, {"detected"}, {"occluded"}, {"probability"}, {"mean_abs_x_m"},
                   {"mean_abs_y_m"}, {"mean_error_m"}, {"min_edge_px"}, {"mean_edge_px"}, {"published_probability"}, {"published_x_m"},
                   {"published_y_m"}});
  for (const auto& c : r.cells) {
    t.AddRow({c.width, c.height, c.tag_size, c.trials, c.detected, c.occluded, c.Probability(), c.mean_abs_x, c.mean_abs_y,
              c.mean_error, c.min_edge_px, c.mean_edge_px, PublishedDetection(c.width, c.height, c.tag_size),
              PublishedErrorX(c.width, c.height), PublishedErrorY(c.width, c.height)});
  }
  return t.ToCsv();
}

std::string EdgeModelCsv(const std::vector<EdgeBin>& bins) {
  report::Table t({{"edge_px"}, {"trials"}, {"detected"}, {"probability"}, {"mean_error_m"}});
  for (const auto& b : bins) t.AddRow({b.edge_px, b.trials, b.detected, b.trials ? double(b.detected) / b.trials : 0.0, b.mean_error});
  return t.ToCsv();
}

}  // namespace birdseye::sim
