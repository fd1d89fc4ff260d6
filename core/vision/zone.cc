#include "core/vision/zone.h"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

#include <yaml-cpp/yaml.h>

#include "core/field/field_layout.h"
#include "core/util/yaml_fields.h"

namespace birdseye::vision {

using util::ConfigError;
using util::Require;


std::string CalibrationId(const Zone& zone) {
  std::ostringstream s;
  s.precision(17);
  const auto& c = zone.camera;
  s << static_cast<int>(c.model) << c.width << c.height << c.fx << c.fy << c.cx << c.cy;
  for (double d : c.distortion) s << d;
  if (c.readout_time_s > 0) s << "r" << c.readout_time_s;  // a global shutter's ids stay as they were
  for (int i = 0; i < 16; ++i) s << zone.polygon_from_camera.matrix().data()[i];
  // FNV-1a, 64 bit.
  uint64_t h = 1469598103934665603ull;
  for (unsigned char ch : s.str()) h = (h ^ ch) * 1099511628211ull;
  char buf[17];
  std::snprintf(buf, sizeof(buf), "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

namespace {
Zone ZoneFromYaml(const YAML::Node& root, const std::string& path);
}  // namespace

Zone LoadZone(const std::string& path) { return ZoneFromYaml(util::LoadYamlFile(path), path); }

Zone ParseZone(const std::string& yaml_text, const std::string& source) {
  YAML::Node root;
  try {
    root = YAML::Load(yaml_text);
  } catch (const YAML::ParserException& e) {
    throw ConfigError(source, "",
                      "malformed YAML at line " + std::to_string(e.mark.line + 1) + ", column " + std::to_string(e.mark.column + 1) +
                          ": " + e.msg);
  } catch (const YAML::Exception& e) {
    throw ConfigError(source, "", std::string("cannot read YAML: ") + e.what());
  }
  if (!root.IsMap()) throw ConfigError(source, "", "expected a zone file (a YAML map)");
  return ZoneFromYaml(root, source);
}

namespace {
Zone ZoneFromYaml(const YAML::Node& root, const std::string& path) {
  using util::Range;
  using util::RequireNumbers;
  util::CheckKeys(root, {"name", "calibration_id", "camera", "polygon_from_camera", "polygon_from_image", "tags_used", "residual_px",
                         "residual_mm", "floor_sigma_mm", "floor_sigma_worst_mm"},
                  path, "");
  Zone z;
  z.name = util::OptionalName(root, "name", "zone", field::kMaxNameLength, path, "");
  const YAML::Node cam = root["camera"];
  if (!cam) throw ConfigError(path, "camera", "missing required key");
  util::CheckKeys(cam, {"model", "image_width", "image_height", "fx_fy_cx_cy", "distortion", "readout_time"}, path, "camera");
  const std::string model = Require<std::string>(cam, "model", path, "camera");
  const auto parsed = geometry::ParseLensModel(model);
  if (!parsed) throw ConfigError(path, "camera.model", "unknown lens model '" + model + "', expected pinhole or fisheye");
  z.camera.model = *parsed;
  z.camera.width = static_cast<int>(util::RequireInteger(cam, "image_width", 1, geometry::kMaxImageSide, path, "camera"));
  z.camera.height = static_cast<int>(util::RequireInteger(cam, "image_height", 1, geometry::kMaxImageSide, path, "camera"));
  const auto k = RequireNumbers(cam, "fx_fy_cx_cy", 4, Range(), path, "camera");
  z.camera.fx = k[0];
  z.camera.fy = k[1];
  z.camera.cx = k[2];
  z.camera.cy = k[3];
  if (cam["distortion"]) z.camera.distortion = RequireNumbers(cam, "distortion", 0, util::Within(-geometry::kMaxDistortion, geometry::kMaxDistortion), path, "camera");
  z.camera.readout_time_s = util::OptionalNumber(cam, "readout_time", 0.0, util::Range{0.0, 1.0, false, false, "s"}, path, "camera");
  std::string why;
  if (!z.camera.Check(&why)) throw ConfigError(path, "camera", why);
  const YAML::Node pose = root["polygon_from_camera"];
  if (!pose) throw ConfigError(path, "polygon_from_camera", "missing required key");
  util::CheckKeys(pose, {"rotation", "translation"}, path, "polygon_from_camera");
  const auto r = RequireNumbers(pose, "rotation", 9, util::Within(-1.001, 1.001), path, "polygon_from_camera");
  const auto t = RequireNumbers(pose, "translation", 3, util::Within(-kMaxCameraCoordinate, kMaxCameraCoordinate, "m"), path,
                                "polygon_from_camera");
  Eigen::Matrix3d rot;
  for (int i = 0; i < 9; ++i) rot(i / 3, i % 3) = r[i];
  if (!((rot.transpose() * rot - Eigen::Matrix3d::Identity()).norm() <= 1e-6) || !(rot.determinant() > 0)) {
    throw ConfigError(path, "polygon_from_camera.rotation", "is not a rotation matrix (orthonormal, determinant +1)");
  }
  if (!(t[2] >= kMinCameraHeight)) {
    throw ConfigError(path, "polygon_from_camera.translation[2]",
                      "the camera must be above the floor: expected z >= " + util::FormatNumber(kMinCameraHeight) + " m, got " +
                          util::FormatNumber(t[2]));
  }
  z.polygon_from_camera.linear() = rot;
  z.polygon_from_camera.translation() = Eigen::Vector3d(t[0], t[1], t[2]);
  if (root["polygon_from_image"]) {
    const auto h = RequireNumbers(root, "polygon_from_image", 9, Range(), path, "");
    Eigen::Matrix3d hm;
    for (int i = 0; i < 9; ++i) hm(i / 3, i % 3) = h[i];
    const double det = hm.determinant();
    if (!std::isfinite(det) || std::abs(det) < 1e-300) throw ConfigError(path, "polygon_from_image", "is not an invertible homography");
    z.polygon_from_image = hm;
  }
  if (root["tags_used"]) {
    for (const double id : RequireNumbers(root, "tags_used", 0, util::Within(0, field::kTagIds - 1), path, "")) {
      if (id != std::floor(id)) throw ConfigError(path, "tags_used", "expected tag ids (integers), got " + util::FormatNumber(id));
      z.tags_used.push_back(static_cast<int>(id));
    }
  }
  z.residual_px = util::OptionalNumber(root, "residual_px", 0.0, util::Within(0, 1e6, "px"), path, "");
  z.residual_mm = util::OptionalNumber(root, "residual_mm", 0.0, util::Within(0, 1e9, "mm"), path, "");
  z.floor_sigma_mm = util::OptionalNumber(root, "floor_sigma_mm", 0.0, util::Within(0, 1e9, "mm"), path, "");
  z.floor_sigma_worst_mm = util::OptionalNumber(root, "floor_sigma_worst_mm", 0.0, util::Within(0, 1e9, "mm"), path, "");
  z.calibration_id = util::OptionalName(root, "calibration_id", CalibrationId(z), field::kMaxNameLength, path, "");
  return z;
}
}  // namespace

void SaveZone(const std::string& path, const Zone& z) {
  YAML::Emitter out;
  out << YAML::Precision(17) << YAML::BeginMap;
  out << YAML::Key << "name" << YAML::Value << z.name;
  out << YAML::Key << "calibration_id" << YAML::Value << (z.calibration_id.empty() ? CalibrationId(z) : z.calibration_id);
  out << YAML::Key << "camera" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "model" << YAML::Value << geometry::ToString(z.camera.model);
  out << YAML::Key << "image_width" << YAML::Value << z.camera.width;
  out << YAML::Key << "image_height" << YAML::Value << z.camera.height;
  out << YAML::Key << "fx_fy_cx_cy" << YAML::Value << YAML::Flow
      << std::vector<double>{z.camera.fx, z.camera.fy, z.camera.cx, z.camera.cy};
  out << YAML::Key << "distortion" << YAML::Value << YAML::Flow << z.camera.distortion;
  if (z.camera.readout_time_s > 0) out << YAML::Key << "readout_time" << YAML::Value << z.camera.readout_time_s;  // s, rolling shutter
  out << YAML::EndMap;
  out << YAML::Key << "polygon_from_camera" << YAML::Value << YAML::BeginMap;
  std::vector<double> r(9);
  for (int i = 0; i < 9; ++i) r[i] = z.polygon_from_camera.linear()(i / 3, i % 3);
  const Eigen::Vector3d t = z.polygon_from_camera.translation();
  out << YAML::Key << "rotation" << YAML::Value << YAML::Flow << r;
  out << YAML::Key << "translation" << YAML::Value << YAML::Flow << std::vector<double>{t.x(), t.y(), t.z()};
  out << YAML::EndMap;
  if (z.polygon_from_image) {
    std::vector<double> h(9);
    for (int i = 0; i < 9; ++i) h[i] = (*z.polygon_from_image)(i / 3, i % 3);
    out << YAML::Key << "polygon_from_image" << YAML::Value << YAML::Flow << h;
  }
  out << YAML::Key << "tags_used" << YAML::Value << YAML::Flow << z.tags_used;
  out << YAML::Key << "residual_px" << YAML::Value << z.residual_px;
  out << YAML::Key << "residual_mm" << YAML::Value << z.residual_mm;
  if (z.floor_sigma_mm > 0) out << YAML::Key << "floor_sigma_mm" << YAML::Value << z.floor_sigma_mm;  // 1 sigma, view centre
  if (z.floor_sigma_worst_mm > 0) out << YAML::Key << "floor_sigma_worst_mm" << YAML::Value << z.floor_sigma_worst_mm;
  out << YAML::EndMap;
  std::ofstream file(path);
  if (!file) throw ConfigError(path, "", "cannot open for writing");
  file << "# birdseye zone file, written by birdseye-calib zone. Camera frame: OpenCV (x right,\n"
          "# y down, z forward); polygon frame: metres, origin lower-left, z up.\n"
       << out.c_str() << "\n";
}

}  // namespace birdseye::vision
