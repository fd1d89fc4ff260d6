#pragma once
// Zone registration from one image of the floor: detect tags on the raw frame, refine their
// corners, solve the camera's pose in the polygon frame, and draw an overlay for a person to
// check (surveyed layout reprojected in green, detected corners in red).
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "core/field/field_layout.h"
#include "core/vision/corner_refiner.h"
#include "core/vision/registration.h"
#include "core/vision/tag_detector.h"
#include "core/vision/zone.h"

namespace birdseye::calib {

struct ZoneCalibOptions {
  vision::TagDetectorOptions detector;
  vision::CornerRefinerOptions refiner;
  vision::RegistrationOptions registration;
  std::string name = "zone";
};

struct ZoneCalibResult {
  vision::Zone zone;
  vision::Registration registration;
  std::vector<vision::ObservedTag> observed;  // known tags seen
  std::vector<int> ignored;                   // tags seen that are not floor/landmark tags
};

std::optional<ZoneCalibResult> CalibrateZone(const geometry::CameraModel& camera, const field::FieldLayout& layout,
                                             const cv::Mat& gray, const ZoneCalibOptions& options, std::string* why);

// A colour overlay of the result on the image.
cv::Mat DrawOverlay(const cv::Mat& gray, const field::FieldLayout& layout, const ZoneCalibResult& result);

}  // namespace birdseye::calib
