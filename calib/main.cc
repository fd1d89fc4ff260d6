// birdseye-calib: camera intrinsics from board views, and zone registration from a floor image.
#include <algorithm>
#include <cstdio>
#include <filesystem>

#include <CLI/CLI.hpp>
#include <opencv2/imgcodecs.hpp>

#include "calib/intrinsics.h"
#include "calib/zone_calib.h"
#include "core/field/field_layout.h"
#include "core/geometry/camera_io.h"
#include "core/util/config_error.h"
#include "core/util/logging.h"

namespace fs = std::filesystem;
using namespace birdseye;

namespace {

cv::Mat ReadGray(const std::string& path) {
  if (!fs::is_regular_file(path)) throw util::ConfigError(path, "", "image not found");
  cv::Mat m = cv::imread(path, cv::IMREAD_GRAYSCALE);
  if (m.empty()) throw util::ConfigError(path, "", "unreadable image (not a decodable image file)");
  return m;
}

struct IntrinsicsArgs {
  std::string images, out, model = "pinhole", board = "chessboard", dictionary = "DICT_6X6_250", format = "opencv";
  calib::BoardOptions b;
};

int RunIntrinsics(IntrinsicsArgs a) {
  const auto model = geometry::ParseLensModel(a.model);
  if (!model) throw util::ConfigError("--model", "", "unknown lens model '" + a.model + "', expected pinhole or fisheye");
  if (a.board == "charuco") {
    a.b.kind = calib::BoardOptions::Kind::kCharuco;
    const auto dict = calib::ParseDictionary(a.dictionary);
    if (!dict) throw util::ConfigError("--dictionary", "", "unknown ArUco dictionary '" + a.dictionary + "'");
    a.b.dictionary = *dict;
  } else if (a.board != "chessboard") {
    throw util::ConfigError("--board", "", "expected chessboard or charuco, got '" + a.board + "'");
  }
  std::string why;
  if (!a.b.Check(&why)) throw util::ConfigError("--board", "", why);
  if (a.format != "opencv" && a.format != "ros") throw util::ConfigError("--format", "", "expected opencv or ros");
  if (!fs::is_directory(a.images)) throw util::ConfigError(a.images, "", "images folder not found");
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(a.images)) {
    std::string ext = e.path().extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), ::tolower);
    if (ext == ".png" || ext == ".jpg" || ext == ".jpeg" || ext == ".bmp" || ext == ".tif" || ext == ".tiff" || ext == ".pgm") {
      files.push_back(e.path());
    }
  }
  std::sort(files.begin(), files.end());
  if (files.empty()) throw util::ConfigError(a.images, "", "no images in the folder");
  std::vector<calib::ViewCorners> views;
  std::vector<std::pair<std::string, std::string>> unusable;
  cv::Size size;
  for (size_t i = 0; i < files.size(); ++i) {
    const std::string name = files[i].filename().string();
    cv::Mat gray = cv::imread(files[i].string(), cv::IMREAD_GRAYSCALE);
    std::string reason;
    if (gray.empty()) {
      reason = "unreadable image";
    } else if (size.area() && gray.size() != size) {
      reason = "image size " + std::to_string(gray.cols) + "x" + std::to_string(gray.rows) + " differs from the first view's";
    } else {
      if (!size.area()) size = gray.size();
      auto v = calib::DetectBoard(gray, a.b, &reason);
      if (v) {
        v->name = name;
        std::printf("[%zu/%zu] %s: %zu corners\n", i + 1, files.size(), name.c_str(), v->image.size());
        views.push_back(*v);
        continue;
      }
    }
    std::printf("[%zu/%zu] %s: not used: %s\n", i + 1, files.size(), name.c_str(), reason.c_str());
    unusable.emplace_back(name, reason);
  }
  std::fflush(stdout);
  const auto r = calib::CalibrateIntrinsics(views, size, *model, &why);
  if (!r) throw util::ConfigError(a.images, "", "calibration failed: " + why);
  for (const auto& [name, reason] : r->rejected) std::printf("dropped %s: %s\n", name.c_str(), reason.c_str());
  std::printf("per-view RMS (px):\n");
  for (const auto& [name, e] : r->view_rms_px) std::printf("  %-28s %.4f\n", name.c_str(), e);
  const auto& c = r->camera;
  std::printf("%s model, %dx%d, %zu views, RMS %.4f px\n", geometry::ToString(c.model).c_str(), c.width, c.height,
              r->view_rms_px.size(), r->rms_px);
  std::printf("fx %.3f fy %.3f cx %.3f cy %.3f distortion", c.fx, c.fy, c.cx, c.cy);
  for (double d : c.distortion) std::printf(" %.6g", d);
  std::printf("\n");
  if (r->uncovered_cells > 0) {
    std::printf("warning: the views leave %d of 16 image cells without corners (%s); add views there\n",
                r->uncovered_cells, r->uncovered.c_str());
  }
  geometry::SaveCamera(a.out, c, a.format == "ros" ? geometry::CameraFileFormat::kRos : geometry::CameraFileFormat::kOpenCv);
  std::printf("wrote %s\n", a.out.c_str());
  return 0;
}

struct ZoneArgs {
  std::string camera, field, image, out, overlay;
  calib::ZoneCalibOptions o;
};

int RunZone(const ZoneArgs& a) {
  const geometry::CameraModel camera = geometry::LoadCamera(a.camera);
  const field::FieldLayout layout = field::LoadFieldLayout(a.field);
  const cv::Mat gray = ReadGray(a.image);
  if (gray.cols != camera.width || gray.rows != camera.height) {
    throw util::ConfigError(a.camera, "image_width, image_height",
                            "camera is calibrated for " + std::to_string(camera.width) + "x" + std::to_string(camera.height) +
                                " but " + a.image + " is " + std::to_string(gray.cols) + "x" + std::to_string(gray.rows));
  }
  std::string why;
  const auto r = calib::CalibrateZone(camera, layout, gray, a.o, &why);
  if (!r) throw util::ConfigError(a.image, "", "zone registration failed: " + why);
  std::printf("%-6s %10s %10s  %s\n", "tag", "rms_px", "rms_mm", "used");
  for (const auto& t : r->registration.tags) {
    std::printf("%-6d %10.4f %10.3f  %s\n", t.id, t.rms_px, t.rms_mm, t.inlier ? "yes" : "no (outlier)");
  }
  if (!r->ignored.empty()) {
    std::printf("ignored %zu tags that are not floor or landmark tags:", r->ignored.size());
    for (int id : r->ignored) std::printf(" %d", id);
    std::printf("\n");
  }
  const auto& z = r->zone;
  const Eigen::Vector3d t = z.polygon_from_camera.translation();
  std::printf("camera at (%.4f, %.4f, %.4f) m in the polygon; %zu tags used, RMS %.4f px, %.3f mm; calibration %s\n",
              t.x(), t.y(), t.z(), z.tags_used.size(), z.residual_px, z.residual_mm, z.calibration_id.c_str());
  if (!z.polygon_from_image) std::printf("note: fewer than 4 floor tags: no floor homography for --mapping homography\n");
  vision::SaveZone(a.out, z);
  std::printf("wrote %s\n", a.out.c_str());
  if (!a.overlay.empty()) {
    if (!cv::imwrite(a.overlay, calib::DrawOverlay(gray, layout, *r))) throw util::ConfigError(a.overlay, "", "cannot write image");
    std::printf("wrote %s\n", a.overlay.c_str());
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"birdseye-calib: camera intrinsics and zone registration"};
  app.require_subcommand(1);
  std::string log_level = "warn";
  app.add_option("--log-level", log_level, "trace, debug, info, warn, error, off");

  IntrinsicsArgs ia;
  auto* intr = app.add_subcommand("intrinsics", "calibrate a camera from board views");
  intr->add_option("--images", ia.images, "folder of board views")->required();
  intr->add_option("--board", ia.board, "chessboard or charuco")->capture_default_str();
  intr->add_option("--cols", ia.b.cols, "chessboard: inner corners across; charuco: squares across")->capture_default_str();
  intr->add_option("--rows", ia.b.rows, "chessboard: inner corners down; charuco: squares down")->capture_default_str();
  intr->add_option("--square", ia.b.square, "square edge, m")->capture_default_str();
  intr->add_option("--marker", ia.b.marker, "charuco marker edge, m")->capture_default_str();
  intr->add_option("--dictionary", ia.dictionary, "charuco ArUco dictionary")->capture_default_str();
  intr->add_option("--model", ia.model, "pinhole or fisheye")->capture_default_str();
  intr->add_option("--format", ia.format, "camera file format: opencv or ros")->capture_default_str();
  intr->add_option("--out", ia.out, "camera file to write")->required();

  ZoneArgs za;
  auto* zone = app.add_subcommand("zone", "register a camera to the polygon from the floor tags it sees");
  zone->add_option("--camera", za.camera, "camera file (OpenCV or ROS YAML)")->required();
  zone->add_option("--field", za.field, "field layout YAML")->required();
  zone->add_option("--image", za.image, "image of the floor from this camera")->required();
  zone->add_option("--out", za.out, "zone file to write")->required();
  zone->add_option("--overlay", za.overlay, "also write an overlay image of the reprojected layout");
  zone->add_option("--name", za.o.name, "zone name")->capture_default_str();
  zone->add_option("--inlier-px", za.o.registration.inlier_px, "tag inlier threshold, px")->capture_default_str();
  zone->add_option("--decimate", za.o.detector.decimate, "libapriltag quad_decimate")->capture_default_str();

  CLI11_PARSE(app, argc, argv);
  try {
    util::InitLogging(log_level);
    if (*intr) return RunIntrinsics(ia);
    return RunZone(za);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "birdseye-calib: error: %s\n", e.what());
    return 2;
  }
}
