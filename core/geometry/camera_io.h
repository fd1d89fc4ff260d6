#pragma once
// Camera files. Reads OpenCV FileStorage YAML (camera_matrix, distortion_coefficients,
// image_width, image_height, and birdseye's optional distortion_model: pinhole|fisheye) and ROS
// camera_info YAML (camera_matrix.data, distortion_model plumb_bob|rational_polynomial|
// equidistant, distortion_coefficients.data). Errors throw util::ConfigError naming the file and
// field.
#include <string>

#include "core/geometry/camera_model.h"

namespace birdseye::geometry {

enum class CameraFileFormat { kOpenCv, kRos };

// Loads a camera file of either format (told apart by its content) and checks the model.
CameraModel LoadCamera(const std::string& path);

// Writes the model; kOpenCv writes FileStorage YAML, kRos a camera_info YAML named camera_name.
void SaveCamera(const std::string& path, const CameraModel& camera, CameraFileFormat format,
                const std::string& camera_name = "birdseye");

}  // namespace birdseye::geometry
