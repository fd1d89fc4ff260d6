#include "core/geometry/camera_io.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <opencv2/core/persistence.hpp>
#include <yaml-cpp/yaml.h>

#include "core/util/yaml_fields.h"

namespace birdseye::geometry {
namespace {

using util::ConfigError;

// camera when CameraModel::Check passes; else the error names the matrix field (image size and
// intrinsics) or the distortion field.
CameraModel Checked(const std::string& path, const CameraModel& camera, const std::string& matrix_field,
                    const std::string& distortion_field) {
  std::string why;
  CameraModel bare = camera;
  bare.distortion.clear();
  if (!bare.Check(&why)) throw ConfigError(path, matrix_field, "invalid camera: " + why);
  if (!camera.Check(&why)) throw ConfigError(path, distortion_field, "invalid camera: " + why);
  return camera;
}

// fs[key] as a matrix; an empty Mat when the key is absent. OpenCV allocates the rows x cols an
// !!opencv-matrix header states before it reads the data, so a header asking for gigabytes is
// refused here first (found by tests/fuzz: fuzz_camera).
cv::Mat ReadSmallMatrix(const cv::FileStorage& fs, const std::string& key, const std::string& path) {
  constexpr int kMaxSide = 16;
  const cv::FileNode node = fs[key];
  cv::Mat m;
  if (node.empty()) return m;
  if (node.isMap()) {
    const cv::FileNode rows = node["rows"], cols = node["cols"];
    if (!rows.isInt() || !cols.isInt() || static_cast<int>(rows) < 0 || static_cast<int>(rows) > kMaxSide ||
        static_cast<int>(cols) < 0 || static_cast<int>(cols) > kMaxSide) {
      throw ConfigError(path, key, "expected an !!opencv-matrix with rows and cols 0.." + std::to_string(kMaxSide));
    }
  }
  try {
    node >> m;
  } catch (const cv::Exception& e) {
    throw ConfigError(path, key, std::string("malformed matrix: ") + e.err);
  }
  return m;
}

// An image side of an OpenCV file: an integer 1..kMaxImageSide (FileNode's int conversion would
// round 1e300 into anything).
int OpenCvSide(const cv::FileNode& node, const std::string& path, const std::string& field) {
  if (!node.isInt() && !node.isReal()) throw ConfigError(path, field, "expected an integer, px");
  const double v = static_cast<double>(node);
  if (!(v >= 1 && v <= kMaxImageSide) || v != std::floor(v)) {
    throw ConfigError(path, field, "expected an integer in 1.." + std::to_string(kMaxImageSide) + " px, got " + util::FormatNumber(v));
  }
  return static_cast<int>(v);
}

CameraModel LoadOpenCv(const std::string& path) {
  cv::FileStorage fs;
  try {
    fs.open(path, cv::FileStorage::READ);
  } catch (const cv::Exception& e) {
    throw ConfigError(path, "", std::string("malformed OpenCV YAML: ") + e.err);
  }
  if (!fs.isOpened()) throw ConfigError(path, "", "cannot open as OpenCV FileStorage");
  cv::Mat k, d;
  k = ReadSmallMatrix(fs, "camera_matrix", path);
  if (k.rows != 3 || k.cols != 3 || k.channels() != 1) throw ConfigError(path, "camera_matrix", "expected a 3x3 matrix");
  d = ReadSmallMatrix(fs, "distortion_coefficients", path);
  if (!d.empty() && d.rows != 1 && d.cols != 1) throw ConfigError(path, "distortion_coefficients", "expected a 1xN or Nx1 matrix");
  LensModel model = LensModel::kPinhole;
  if (!fs["distortion_model"].empty()) {
    const std::string name = static_cast<std::string>(fs["distortion_model"]);
    const auto parsed = ParseLensModel(name);
    if (!parsed) {
      throw ConfigError(path, "distortion_model",
                        "unknown lens model '" + name + "', expected pinhole or fisheye");
    }
    model = *parsed;
  }
  if (fs["image_width"].empty()) throw ConfigError(path, "image_width", "missing required key");
  if (fs["image_height"].empty()) throw ConfigError(path, "image_height", "missing required key");
  const int w = OpenCvSide(fs["image_width"], path, "image_width");
  const int h = OpenCvSide(fs["image_height"], path, "image_height");
  if (d.empty()) d = cv::Mat(1, 0, CV_64F);
  CameraModel camera = CameraModel::FromOpenCv(model, k, d, w, h);
  if (!fs["readout_time"].empty()) {
    const cv::FileNode node = fs["readout_time"];
    if (!node.isReal() && !node.isInt()) throw ConfigError(path, "readout_time", "expected a number of seconds");
    camera.readout_time_s = static_cast<double>(node);
    if (!(camera.readout_time_s >= 0 && camera.readout_time_s <= 1)) {
      throw ConfigError(path, "readout_time", "expected 0..1 s (0: global shutter), got " + util::FormatNumber(camera.readout_time_s));
    }
  }
  return Checked(path, camera, "camera_matrix", "distortion_coefficients");
}

std::vector<double> RosMatrix(const YAML::Node& root, const std::string& key,
                              const std::string& path, size_t expected) {
  if (root[key]) util::CheckKeys(root[key], {"rows", "cols", "data"}, path, key);
  const YAML::Node data = root[key] ? root[key]["data"] : YAML::Node();
  if (!data || !data.IsSequence()) throw ConfigError(path, key + ".data", "missing required list");
  std::vector<double> v;
  try {
    v = data.as<std::vector<double>>();
  } catch (const YAML::Exception&) {
    throw ConfigError(path, key + ".data", "expected a list of numbers");
  }
  for (size_t i = 0; i < v.size(); ++i) {
    if (!std::isfinite(v[i])) throw ConfigError(path, key + ".data[" + std::to_string(i) + "]", "expected a finite number, got " + util::FormatNumber(v[i]));
  }
  if (expected && v.size() != expected) {
    throw ConfigError(path, key + ".data",
                      "expected " + std::to_string(expected) + " numbers, got " +
                          std::to_string(v.size()));
  }
  return v;
}

CameraModel LoadRos(const std::string& path) {
  const YAML::Node root = util::LoadYamlFile(path);
  util::CheckKeys(root, {"image_width", "image_height", "camera_name", "camera_matrix", "distortion_model", "distortion_coefficients",
                         "rectification_matrix", "projection_matrix", "readout_time"},
                  path, "");
  CameraModel c;
  c.width = static_cast<int>(util::RequireInteger(root, "image_width", 1, kMaxImageSide, path, ""));
  c.height = static_cast<int>(util::RequireInteger(root, "image_height", 1, kMaxImageSide, path, ""));
  const auto k = RosMatrix(root, "camera_matrix", path, 9);
  c.fx = k[0];
  c.cx = k[2];
  c.fy = k[4];
  c.cy = k[5];
  const std::string model = util::Optional<std::string>(root, "distortion_model", "plumb_bob", path, "");
  const auto parsed = ParseLensModel(model);
  if (!parsed) {
    throw ConfigError(path, "distortion_model",
                      "unknown lens model '" + model +
                          "', expected plumb_bob, rational_polynomial or equidistant");
  }
  c.model = *parsed;
  if (root["distortion_coefficients"]) c.distortion = RosMatrix(root, "distortion_coefficients", path, 0);
  c.readout_time_s = util::OptionalNumber(root, "readout_time", 0.0, util::Range{0.0, 1.0, false, false, "s"}, path, "");
  for (const char* key : {"rectification_matrix", "projection_matrix"}) {
    if (root[key]) RosMatrix(root, key, path, key[0] == 'r' ? 9 : 12);  // not used, but refused when malformed
  }
  // ROS plumb_bob always lists 5 values; trailing zeros of rational_polynomial are kept.
  return Checked(path, c, "camera_matrix.data", "distortion_coefficients.data");
}

}  // namespace

CameraModel LoadCamera(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw ConfigError(path, "", "file not found or unreadable");
  std::stringstream buffer;
  buffer << in.rdbuf();
  const std::string text = buffer.str();
  if (text.rfind("%YAML:1.0", 0) == 0 || text.find("!!opencv-matrix") != std::string::npos) {
    return LoadOpenCv(path);
  }
  return LoadRos(path);
}

void SaveCamera(const std::string& path, const CameraModel& camera, CameraFileFormat format,
                const std::string& camera_name) {
  if (format == CameraFileFormat::kOpenCv) {
    cv::FileStorage fs(path, cv::FileStorage::WRITE);
    if (!fs.isOpened()) throw ConfigError(path, "", "cannot open for writing");
    fs << "image_width" << camera.width << "image_height" << camera.height;
    fs << "distortion_model" << ToString(camera.model);
    fs << "camera_matrix" << camera.CameraMatrix();
    fs << "distortion_coefficients" << camera.DistCoeffs();
    if (camera.readout_time_s > 0) fs << "readout_time" << camera.readout_time_s;
    return;
  }
  YAML::Emitter out;
  out << YAML::BeginMap;
  out << YAML::Key << "image_width" << YAML::Value << camera.width;
  out << YAML::Key << "image_height" << YAML::Value << camera.height;
  out << YAML::Key << "camera_name" << YAML::Value << camera_name;
  auto matrix = [&](const char* key, int rows, int cols, const std::vector<double>& data) {
    out << YAML::Key << key << YAML::Value << YAML::BeginMap;
    out << YAML::Key << "rows" << YAML::Value << rows << YAML::Key << "cols" << YAML::Value << cols;
    out << YAML::Key << "data" << YAML::Value << YAML::Flow << data << YAML::EndMap;
  };
  out << YAML::Precision(17);
  matrix("camera_matrix", 3, 3, {camera.fx, 0, camera.cx, 0, camera.fy, camera.cy, 0, 0, 1});
  std::string model = "plumb_bob";
  if (camera.model == LensModel::kFisheye) model = "equidistant";
  else if (camera.distortion.size() == 8) model = "rational_polynomial";
  out << YAML::Key << "distortion_model" << YAML::Value << model;
  std::vector<double> d = camera.distortion;
  if (camera.model == LensModel::kPinhole && d.size() < 5) d.resize(5, 0.0);
  if (camera.model == LensModel::kFisheye && d.size() < 4) d.resize(4, 0.0);
  matrix("distortion_coefficients", 1, static_cast<int>(d.size()), d);
  matrix("rectification_matrix", 3, 3, {1, 0, 0, 0, 1, 0, 0, 0, 1});
  matrix("projection_matrix", 3, 4, {camera.fx, 0, camera.cx, 0, 0, camera.fy, camera.cy, 0, 0, 0, 1, 0});
  if (camera.readout_time_s > 0) out << YAML::Key << "readout_time" << YAML::Value << camera.readout_time_s;  // s, rolling shutter
  out << YAML::EndMap;
  std::ofstream file(path);
  if (!file) throw ConfigError(path, "", "cannot open for writing");
  file << out.c_str() << "\n";
}

}  // namespace birdseye::geometry
