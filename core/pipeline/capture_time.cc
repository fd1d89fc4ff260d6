#include "core/pipeline/capture_time.h"

#include <algorithm>
#include <cmath>

#include "core/util/config_error.h"

namespace birdseye::pipeline {

bool CaptureTimingOptions::Check(std::string* why) const {
  // -1 exactly is "the zone camera's"; anything else must be a readout time.
  if (readout_time_s != -1 && !(readout_time_s >= 0 && readout_time_s <= 1)) {
    return util::Reject(why, "--readout-time: expected 0..1 s (0: global shutter), got " + util::FormatNumber(readout_time_s));
  }
  if (!(exposure_time_s >= 0 && exposure_time_s <= 1)) {
    return util::Reject(why, "--exposure-time: expected 0..1 s (0: not known), got " + util::FormatNumber(exposure_time_s));
  }
  return true;
}

FrameTiming TimingOf(const CaptureTimingOptions& options, const geometry::CameraModel& camera, double frame_exposure_s) {
  FrameTiming t;
  t.rows = camera.height;
  t.readout_s = options.readout_time_s >= 0 ? options.readout_time_s : camera.readout_time_s;
  // A source's exposure outside 0..1 s (a driver's unit misread) is not trusted: the option's.
  t.exposure_s = frame_exposure_s > 0 && frame_exposure_s <= 1 ? frame_exposure_s : options.exposure_time_s;
  return t;
}

double TagCentreRow(const std::array<Eigen::Vector2d, 4>& c) {
  // c0 + s (c2 - c0) = c1 + u (c3 - c1), solved for s by 2-D cross products.
  const Eigen::Vector2d d0 = c[2] - c[0], d1 = c[3] - c[1], w = c[1] - c[0];
  const double denominator = d0.x() * d1.y() - d0.y() * d1.x();
  const double mean = (c[0].y() + c[1].y() + c[2].y() + c[3].y()) / 4;
  if (std::abs(denominator) < 1e-12 * (d0.squaredNorm() + d1.squaredNorm() + 1e-300)) return mean;
  const double s = (w.x() * d1.y() - w.y() * d1.x()) / denominator;
  const double row = c[0].y() + s * d0.y();
  return std::isfinite(row) ? row : mean;
}

int64_t RowInstantNs(int64_t frame_t_capture_ns, double row, const FrameTiming& timing) {
  double offset_s = timing.exposure_s / 2;
  if (timing.rows > 1 && timing.readout_s > 0 && std::isfinite(row)) {
    offset_s += std::clamp(row, 0.0, timing.rows - 1.0) / (timing.rows - 1) * timing.readout_s;
  }
  return frame_t_capture_ns + static_cast<int64_t>(std::llround(offset_s * 1e9));
}

}  // namespace birdseye::pipeline
