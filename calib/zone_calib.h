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
  vision::TagDetectorOptions detector;        // libapriltag on the raw frame
  vision::CornerRefinerOptions refiner;       // corners refined on undistorted edges
  vision::RegistrationOptions registration;   // pose solve, inlier threshold in px
  std::string name = "zone";                  // the zone's name in the zone file
  // False with *why naming the part out of range (name, detector, refiner, registration).
  bool Check(std::string* why) const;
};

struct ZoneCalibResult {
  vision::Zone zone;
  vision::Registration registration;
  std::vector<vision::ObservedTag> observed;  // known tags seen
  std::vector<int> ignored;                   // tags seen that are not floor/landmark tags
};

// Registers the camera from the floor and landmark tags it sees in gray (the raw frame, the
// camera's size). nullopt with *why for options out of range, an image of another size, or a
// failed registration (too few tags, no inliers).
std::optional<ZoneCalibResult> CalibrateZone(const geometry::CameraModel& camera, const field::FieldLayout& layout,
                                             const cv::Mat& gray, const ZoneCalibOptions& options, std::string* why);

// A colour overlay of the result on the image.
cv::Mat DrawOverlay(const cv::Mat& gray, const field::FieldLayout& layout, const ZoneCalibResult& result);

}  // namespace birdseye::calib
