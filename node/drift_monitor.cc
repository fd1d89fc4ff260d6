#include "node/drift_monitor.h"

#include <cmath>
#include <cstdlib>

#include <spdlog/fmt/fmt.h>

#include "core/util/config_error.h"

namespace birdseye::node {
namespace {

using geometry::Isometry3;

// RMS corner reprojection of one tag through camera_from_polygon, px (1e9 behind the camera).
double TagRmsPx(const geometry::CameraModel& camera, const std::array<Eigen::Vector3d, 4>& corners,
                const std::array<Eigen::Vector2d, 4>& pixels, const Isometry3& camera_from_polygon) {
  double sum = 0;
  for (int k = 0; k < 4; ++k) {
    const auto p = camera.Project(camera_from_polygon * corners[k]);
    if (!p) return 1e9;
    sum += (*p - pixels[k]).squaredNorm();
  }
  return std::sqrt(sum / 4);
}

// The floor point (z = 0) a normalized ray meets through polygon_from_camera; nullopt when it
// points away from the floor.
std::optional<Eigen::Vector3d> FloorPoint(const Eigen::Vector2d& normalized, const Isometry3& polygon_from_camera) {
  const Eigen::Vector3d origin = polygon_from_camera.translation();
  const Eigen::Vector3d dir = polygon_from_camera.linear() * Eigen::Vector3d(normalized.x(), normalized.y(), 1);
  if (!(dir.z() * origin.z() < 0)) return std::nullopt;
  return origin - origin.z() / dir.z() * dir;
}

}  // namespace

bool DriftOptions::Check(std::string* why) const {
  auto fail = [why](const std::string& reason) { return util::Reject(why, reason); };
  if (!(rate_hz >= 0 && rate_hz <= 100)) return fail("--drift-rate: expected 0 (off) .. 100 Hz, got " + util::FormatNumber(rate_hz));
  if (!(window_s >= 0.1 && window_s <= 3600)) return fail("--drift-window: expected 0.1..3600 s, got " + util::FormatNumber(window_s));
  if (min_tags < 1 || min_tags > 1000) return fail("--drift-min-tags: expected 1..1000, got " + std::to_string(min_tags));
  if (!(threshold_mm > 0 && threshold_mm <= 1e4)) {
    return fail("--moved-threshold: expected > 0 and <= 10000 mm, got " + util::FormatNumber(threshold_mm));
  }
  if (!(max_live_rms_px > 0) || !(max_scatter_px > 0) || !(inlier_px > 0)) {
    return fail("drift max_live_rms_px, max_scatter_px, inlier_px: expected > 0 px");
  }
  if (grid < 2 || grid > 200) return fail("drift grid: expected 2..200, got " + std::to_string(grid));
  return refiner.Check(why);
}

std::string ToString(const DriftOptions& o) {
  return fmt::format("drift-rate={}Hz drift-window={}s drift-min-tags={} moved-threshold={}mm auto-reregister={}", o.rate_hz,
                     o.window_s, o.min_tags, o.threshold_mm, o.auto_reregister);
}

DriftOptions WithRefiner(DriftOptions options, const vision::CornerRefinerOptions& refiner) {
  options.refiner = refiner;
  return options;
}

void FillDrift(const DriftReport& r, uint64_t reregistrations, messages::NodeStatus* st) {
  const bool measured = r.tags > 0;
  st->drift_tags = r.tags;
  st->drift_mm = measured ? r.drift_mm : 0;
  st->drift_floor_mm = measured ? r.drift_floor_mm : 0;
  st->drift_px = measured ? r.drift_px : 0;
  st->reregistrations = reregistrations;
}

double FloorShiftRmsMm(const geometry::CameraModel& camera, const Isometry3& a, const Isometry3& b, int grid) {
  double sum = 0;
  int n = 0;
  for (int j = 0; j < grid; ++j) {
    for (int i = 0; i < grid; ++i) {
      const Eigen::Vector2d px((i + 0.5) / grid * camera.width - 0.5, (j + 0.5) / grid * camera.height - 0.5);
      const auto ray = camera.Undistort(px);
      if (!ray) continue;
      const auto pa = FloorPoint(*ray, a), pb = FloorPoint(*ray, b);
      if (!pa || !pb) continue;
      sum += (*pa - *pb).squaredNorm();
      ++n;
    }
  }
  return n ? 1000 * std::sqrt(sum / n) : 0.0;
}

DriftMonitor::DriftMonitor(const vision::Zone& zone, const field::FieldLayout& layout, const DriftOptions& options)
    : zone_(zone), layout_(layout), options_(options) {
  if (!options.Check()) std::abort();
}

bool DriftMonitor::Feed(const cv::Mat& gray, const std::vector<vision::TagDetection>& known, int64_t t_ns) {
  if (options_.rate_hz <= 0 || gray.empty() || gray.type() != CV_8UC1) return false;
  if (sampled_ && t_ns < newest_ns_) {
    // The source went back in time (a file source restarted): the window no longer means anything.
    samples_.clear();
    next_sample_ns_ = 0;
    sampled_ = false;
  }
  if (sampled_ && t_ns < next_sample_ns_) return false;
  const int64_t period_ns = static_cast<int64_t>(1e9 / options_.rate_hz);
  next_sample_ns_ = sampled_ ? next_sample_ns_ + period_ns : t_ns + period_ns;
  if (next_sample_ns_ <= t_ns) next_sample_ns_ = t_ns + period_ns;  // frames slower than the rate
  sampled_ = true;
  newest_ns_ = t_ns;
  for (const auto& d : known) {
    if (!layout_.KnownTagCorners(d.id)) continue;
    const auto corners = vision::RefineCorners(gray, zone_.camera, d, options_.refiner);
    if (!corners) continue;
    samples_[d.id].push_back({t_ns, corners->pixels});
  }
  Check(t_ns);
  return true;
}

std::vector<vision::ObservedTag> DriftMonitor::Pooled() const {
  std::vector<vision::ObservedTag> pooled;
  for (const auto& [id, samples] : samples_) {
    if (samples.empty()) continue;
    vision::ObservedTag tag;
    tag.id = id;
    bool ok = true;
    for (int k = 0; k < 4 && ok; ++k) {
      Eigen::Vector2d mean = Eigen::Vector2d::Zero();
      for (const auto& s : samples) mean += s.pixels[k];
      mean /= static_cast<double>(samples.size());
      tag.corners.pixels[k] = mean;
      const auto n = zone_.camera.Undistort(mean);
      if (!n) ok = false;
      else tag.corners.normalized[k] = *n;
    }
    tag.corners.refined = true;
    if (ok) pooled.push_back(tag);
  }
  return pooled;
}

void DriftMonitor::Check(int64_t t_ns) {
  const int64_t window_ns = static_cast<int64_t>(options_.window_s * 1e9);
  for (auto it = samples_.begin(); it != samples_.end();) {
    auto& q = it->second;
    while (!q.empty() && q.front().t_ns < t_ns - window_ns) q.pop_front();
    it = q.empty() ? samples_.erase(it) : std::next(it);
  }
  DriftReport r;
  r.t_ns = t_ns;
  for (const auto& [id, q] : samples_) r.samples += q.size();
  const auto pooled = Pooled();
  struct Known {
    const vision::ObservedTag* tag;
    std::array<Eigen::Vector3d, 4> corners;
  };
  std::vector<Known> known;
  for (const auto& t : pooled) known.push_back({&t, *layout_.KnownTagCorners(t.id)});
  const Isometry3 camera_from_zone = zone_.polygon_from_camera.inverse();
  std::vector<const Known*> inliers;
  auto gate = [&](const Isometry3& camera_from_polygon, double threshold) {
    inliers.clear();
    for (const auto& k : known) {
      if (TagRmsPx(zone_.camera, k.corners, k.tag->corners.pixels, camera_from_polygon) < threshold) inliers.push_back(&k);
    }
  };
  auto refine = [&](const Isometry3& start) {
    std::vector<Eigen::Vector3d> points;
    std::vector<Eigen::Vector2d> pixels;
    for (const Known* k : inliers) {
      for (int c = 0; c < 4; ++c) {
        points.push_back(k->corners[c]);
        pixels.push_back(k->tag->corners.pixels[c]);
      }
    }
    return vision::RefinePose(zone_.camera, points, pixels, start);
  };
  const size_t min_tags = static_cast<size_t>(options_.min_tags);
  std::optional<Isometry3> camera_from_live;
  if (known.size() >= min_tags) {
    // From the zone's pose: all tags, then tightening gates (a tag half hidden in every frame of
    // the window, or moved on the floor, drops out).
    Isometry3 pose = camera_from_zone;
    for (const double threshold : {1e12, 4 * options_.inlier_px, options_.inlier_px}) {
      gate(pose, threshold);
      if (inliers.size() < min_tags) break;
      pose = refine(pose);
    }
    gate(pose, options_.inlier_px);
    if (inliers.size() >= min_tags) {
      camera_from_live = pose;
    } else {
      // Moved too far for the zone's pose to start from: a full registration.
      vision::RegistrationOptions ro;
      ro.inlier_px = options_.inlier_px;
      ro.min_tags = options_.min_tags;
      if (const auto reg = vision::RegisterCamera(zone_.camera, layout_, pooled, ro, nullptr)) {
        gate(reg->polygon_from_camera.inverse(), options_.inlier_px);
        if (inliers.size() >= min_tags) camera_from_live = reg->polygon_from_camera.inverse();
      }
    }
  }
  if (camera_from_live) {
    const Isometry3 live = camera_from_live->inverse();
    double live_sum = 0, zone_sum = 0;
    for (const Known* k : inliers) {
      live_sum += std::pow(TagRmsPx(zone_.camera, k->corners, k->tag->corners.pixels, *camera_from_live), 2);
      zone_sum += std::pow(TagRmsPx(zone_.camera, k->corners, k->tag->corners.pixels, camera_from_zone), 2);
    }
    double scatter_sum = 0;
    uint64_t scatter_n = 0;
    for (const Known* k : inliers) {
      for (const auto& s : samples_.at(k->tag->id)) {
        for (int c = 0; c < 4; ++c) scatter_sum += (s.pixels[c] - k->tag->corners.pixels[c]).squaredNorm();
        scatter_n += 4;
      }
    }
    r.tags = static_cast<uint32_t>(inliers.size());
    r.live_rms_px = std::sqrt(live_sum / inliers.size());
    r.drift_px = std::sqrt(zone_sum / inliers.size());
    r.scatter_px = scatter_n ? std::sqrt(scatter_sum / scatter_n) : 0;
    r.drift_mm = 1000 * (live.translation() - zone_.polygon_from_camera.translation()).norm();
    r.drift_floor_mm = FloorShiftRmsMm(zone_.camera, zone_.polygon_from_camera, live, options_.grid);
    r.polygon_from_camera_live = live;
  }
  report_ = r;
}

bool DriftMonitor::ShouldReregister() const {
  const DriftReport& r = report_;
  return options_.auto_reregister && r.tags >= static_cast<uint32_t>(options_.min_tags) &&
         r.drift_floor_mm > options_.threshold_mm && r.live_rms_px < options_.max_live_rms_px &&
         r.scatter_px < options_.max_scatter_px;
}

std::optional<vision::Zone> DriftMonitor::Reregistered(std::string* why) const {
  vision::RegistrationOptions ro;
  ro.inlier_px = options_.inlier_px;
  ro.min_tags = options_.min_tags;
  std::string reason;
  const auto reg = vision::RegisterCamera(zone_.camera, layout_, Pooled(), ro, &reason);
  if (!reg) {
    util::Reject(why, reason);
    return std::nullopt;
  }
  const double disagree_mm = FloorShiftRmsMm(zone_.camera, reg->polygon_from_camera, report_.polygon_from_camera_live, options_.grid);
  if (disagree_mm > 0.1 * options_.threshold_mm) {
    util::Reject(why, "the full registration and the live pose disagree by " + util::FormatNumber(disagree_mm) + " mm at the floor");
    return std::nullopt;
  }
  return vision::WithRegistration(zone_, *reg);
}

void DriftMonitor::Reset(const vision::Zone& zone) {
  zone_ = zone;
  samples_.clear();
  report_ = DriftReport{};
}

}  // namespace birdseye::node
