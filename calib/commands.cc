#include "calib/commands.h"

#include <algorithm>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <filesystem>
#include <sstream>
#include <stdexcept>

#include <opencv2/imgcodecs.hpp>

#include "core/field/field_layout.h"
#include "core/geometry/camera_io.h"
#include "core/util/config_error.h"
#include "core/util/delimited.h"
#include "core/util/image_header.h"
#include "core/util/logging.h"
#include "remote/camera_client.h"
#include "core/util/number_lists.h"

namespace birdseye::calib {
namespace {

namespace fs = std::filesystem;

// printf onto the end of *s.
void Appendf(std::string* s, const char* format, ...) __attribute__((format(printf, 2, 3)));
void Appendf(std::string* s, const char* format, ...) {
  va_list args;
  va_start(args, format);
  va_list again;
  va_copy(again, args);
  const int n = std::vsnprintf(nullptr, 0, format, args);
  va_end(args);
  if (n > 0) {
    const size_t at = s->size();
    s->resize(at + n + 1);
    std::vsnprintf(s->data() + at, n + 1, format, again);
    s->resize(at + n);
  }
  va_end(again);
}

// A number as a person would type it (0.04, not 0.040000).
std::string Num(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

cv::Mat ReadGray(const std::string& path) {
  if (!fs::is_regular_file(path)) throw util::ConfigError(path, "", "image not found");
  std::string why;
  if (!util::CheckImageFile(path, util::kMaxImagePixels, &why)) throw util::ConfigError(path, "", "unreadable image: " + why);
  cv::Mat m = cv::imread(path, cv::IMREAD_GRAYSCALE);
  if (m.empty()) throw util::ConfigError(path, "", "unreadable image (not a decodable image file)");
  return m;
}

}  // namespace

bool CheckBoardFlags(const std::string& board, const std::string& dictionary, const BoardOptions& b, std::string* why) {
  auto fail = [why](const std::string& reason) { return util::Reject(why, reason); };
  if (board != "chessboard" && board != "charuco") return fail("--board must be chessboard or charuco, not '" + board + "'");
  if (b.cols < 2 || b.cols > 100) return fail("--cols must be 2..100 (chessboard: inner corners across; charuco: squares across)");
  if (b.rows < 2 || b.rows > 100) return fail("--rows must be 2..100 (chessboard: inner corners down; charuco: squares down)");
  if (!(b.square > 0 && b.square <= 1)) return fail("--square must be within (0, 1] m, got " + Num(b.square));
  if (board == "charuco") {
    if (!(b.marker > 0 && b.marker < b.square)) return fail("--marker must be within (0, --square) m for a ChArUco board");
    const auto dict = ParseDictionary(dictionary);
    if (!dict || *dict > 20) return fail("--dictionary: unknown ArUco dictionary '" + dictionary + "' (DICT_6X6_250 style, or an id 0..20)");
  }
  return BoardFromFlags(board, dictionary, b).Check(why);
}

BoardOptions BoardFromFlags(const std::string& board, const std::string& dictionary, const BoardOptions& geometry) {
  BoardOptions b = geometry;
  b.kind = board == "charuco" ? BoardOptions::Kind::kCharuco : BoardOptions::Kind::kChessboard;
  if (b.kind == BoardOptions::Kind::kCharuco) {
    if (const auto dict = ParseDictionary(dictionary)) b.dictionary = *dict;
  }
  return b;
}

bool IntrinsicsOptions::Check(std::string* why) const {
  auto fail = [why](const std::string& reason) { return util::Reject(why, reason); };
  if (images.empty()) return fail("--images must name a folder of board views");
  if (out.empty()) return fail("--out must name the camera file to write");
  if (!geometry::ParseLensModel(model)) return fail("--model: unknown lens model '" + model + "', expected pinhole or fisheye");
  if (format != "opencv" && format != "ros") return fail("--format must be opencv or ros, not '" + format + "'");
  if (!(readout_time_s >= 0 && readout_time_s <= 1)) return fail("--readout-time must be within [0, 1] s (0: global shutter), got " + Num(readout_time_s));
  return CheckBoardFlags(board, dictionary, board_geometry, why);
}

BoardOptions BoardFor(const IntrinsicsOptions& o) { return BoardFromFlags(o.board, o.dictionary, o.board_geometry); }

std::string ToString(const IntrinsicsOptions& o) {
  std::ostringstream s;
  s << "images=" << o.images << " out=" << o.out << " board=" << o.board << " cols=" << o.board_geometry.cols
    << " rows=" << o.board_geometry.rows << " square=" << o.board_geometry.square;
  if (o.board == "charuco") s << " marker=" << o.board_geometry.marker << " dictionary=" << o.dictionary;
  s << " model=" << o.model << " format=" << o.format;
  if (o.readout_time_s > 0) s << " readout-time=" << o.readout_time_s;
  return s.str();
}

std::vector<std::string> ListImages(const std::string& folder) {
  if (!fs::is_directory(folder)) throw util::ConfigError(folder, "", "images folder not found");
  std::vector<std::string> files;
  for (const auto& e : fs::directory_iterator(folder)) {
    if (!e.is_regular_file()) continue;
    std::string ext = e.path().extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), ::tolower);
    if (ext == ".png" || ext == ".jpg" || ext == ".jpeg" || ext == ".bmp" || ext == ".tif" || ext == ".tiff" || ext == ".pgm") {
      files.push_back(e.path().string());
    }
  }
  std::sort(files.begin(), files.end());
  if (files.empty()) throw util::ConfigError(folder, "", "no images in the folder");
  return files;
}

std::string IntrinsicsReport(const IntrinsicsResult& r) {
  std::string s;
  for (const auto& [name, reason] : r.rejected) Appendf(&s, "dropped %s: %s\n", name.c_str(), reason.c_str());
  Appendf(&s, "per-view RMS (px):\n");
  for (const auto& [name, e] : r.view_rms_px) Appendf(&s, "  %-28s %.4f\n", name.c_str(), e);
  const auto& c = r.camera;
  Appendf(&s, "%s model, %dx%d, %zu views, RMS %.4f px\n", geometry::ToString(c.model).c_str(), c.width, c.height,
          r.view_rms_px.size(), r.rms_px);
  Appendf(&s, "fx %.3f fy %.3f cx %.3f cy %.3f distortion", c.fx, c.fy, c.cx, c.cy);
  for (double d : c.distortion) Appendf(&s, " %.6g", d);
  Appendf(&s, "\n");
  if (r.uncovered_cells > 0) {
    Appendf(&s, "warning: the views leave %d of 16 image cells without corners (%s); add views there\n", r.uncovered_cells,
            r.uncovered.c_str());
  }
  return s;
}

int RunIntrinsics(const IntrinsicsOptions& o) {
  std::string why;
  if (!o.Check(&why)) throw std::invalid_argument(why);
  BE_LOG_INFO("birdseye-calib intrinsics: {}", ToString(o));
  const auto model = *geometry::ParseLensModel(o.model);
  const BoardOptions board = BoardFor(o);
  const std::vector<std::string> files = ListImages(o.images);
  std::vector<ViewCorners> views;
  cv::Size size;
  for (size_t i = 0; i < files.size(); ++i) {
    const std::string name = fs::path(files[i]).filename().string();
    std::string reason;
    const bool decodable = util::CheckImageFile(files[i], util::kMaxImagePixels, &reason);  // size from the header first
    const cv::Mat gray = decodable ? cv::imread(files[i], cv::IMREAD_GRAYSCALE) : cv::Mat();
    if (!decodable) {
      reason = "unreadable image: " + reason;
    } else if (gray.empty()) {
      reason = "unreadable image";
    } else if (size.area() && gray.size() != size) {
      reason = "image size " + std::to_string(gray.cols) + "x" + std::to_string(gray.rows) + " differs from the first view's";
    } else {
      if (!size.area()) size = gray.size();
      auto v = DetectBoard(gray, board, &reason);
      if (v) {
        v->name = name;
        std::printf("[%zu/%zu] %s: %zu corners\n", i + 1, files.size(), name.c_str(), v->image.size());
        views.push_back(*v);
        continue;
      }
    }
    std::printf("[%zu/%zu] %s: not used: %s\n", i + 1, files.size(), name.c_str(), reason.c_str());
  }
  std::fflush(stdout);
  const auto r = CalibrateIntrinsics(views, size, model, &why);
  if (!r) throw util::ConfigError(o.images, "", "calibration failed: " + why);
  std::fputs(IntrinsicsReport(*r).c_str(), stdout);
  geometry::CameraModel camera = r->camera;
  camera.readout_time_s = o.readout_time_s;  // a property of the sensor, not of the board views
  if (camera.readout_time_s > 0) std::printf("rolling shutter: readout_time %g s\n", camera.readout_time_s);
  geometry::SaveCamera(o.out, camera, o.format == "ros" ? geometry::CameraFileFormat::kRos : geometry::CameraFileFormat::kOpenCv);
  std::printf("wrote %s\n", o.out.c_str());
  return 0;
}

bool ZoneOptions::Check(std::string* why) const {
  auto fail = [why](const std::string& reason) { return util::Reject(why, reason); };
  if (camera.empty()) return fail("--camera must name a camera file");
  if (field.empty()) return fail("--field must name a field layout file");
  if (image.empty() == node.empty()) {
    return fail("--image or --node: give exactly one (an image of the floor, or a node's --serve endpoint to take live frames from)");
  }
  if (!node.empty()) {
    if (!remote::CameraClientOptions{node, timeout_s}.Check(why)) return false;  // --node, --timeout
    if (frames < 1 || frames > 1000) return fail("--frames must be within [1, 1000], got " + std::to_string(frames));
  }
  if (out.empty()) return fail("--out must name the zone file to write");
  if (calib.name.empty()) return fail("--name must not be empty");
  if (!(calib.registration.inlier_px > 0 && calib.registration.inlier_px <= 50)) {
    return fail("--inlier-px must be within (0, 50] px, got " + Num(calib.registration.inlier_px));
  }
  if (!(calib.detector.decimate >= 1 && calib.detector.decimate <= 16)) {
    return fail("--decimate must be within [1, 16] (1: full resolution), got " + Num(calib.detector.decimate));
  }
  if (refine_lens != "auto" && refine_lens != "on" && refine_lens != "off") {
    return fail("--refine-lens must be auto, on or off, got '" + refine_lens + "'");
  }
  if (!(calib.lens.focal_sigma >= 0 && calib.lens.focal_sigma <= 1)) {
    return fail("--focal-sigma must be within [0, 1] (a fraction of the focal length; 0 holds it), got " + Num(calib.lens.focal_sigma));
  }
  if (!(calib.lens.centre_sigma_px >= 0 && calib.lens.centre_sigma_px <= 10000)) {
    return fail("--centre-sigma must be within [0, 10000] px (0 holds the principal point), got " + Num(calib.lens.centre_sigma_px));
  }
  return calib.Check(why);
}

std::string ToString(const ZoneOptions& o) {
  std::ostringstream s;
  s << "camera=" << o.camera << " field=" << o.field;
  if (o.node.empty()) {
    s << " image=" << o.image;
  } else {
    s << " node=" << o.node << " frames=" << o.frames << " timeout=" << o.timeout_s;
  }
  s << " out=" << o.out
    << " overlay=" << (o.overlay.empty() ? "(none)" : o.overlay) << " name=" << o.calib.name
    << " inlier-px=" << o.calib.registration.inlier_px << " decimate=" << o.calib.detector.decimate
    << " refine-lens=" << o.refine_lens << " focal-sigma=" << o.calib.lens.focal_sigma << " centre-sigma=" << o.calib.lens.centre_sigma_px;
  return s.str();
}

std::string ZoneReport(const ZoneCalibResult& r) {
  std::string s;
  Appendf(&s, "%-6s %10s %10s  %s\n", "tag", "rms_px", "rms_mm", "used");
  for (const auto& t : r.registration.tags) {
    Appendf(&s, "%-6d %10.4f %10.3f  %s\n", t.id, t.rms_px, t.rms_mm, t.inlier ? "yes" : "no (outlier)");
  }
  if (!r.ignored.empty()) {
    Appendf(&s, "ignored %zu tags that are not floor or landmark tags:", r.ignored.size());
    for (int id : r.ignored) Appendf(&s, " %d", id);
    Appendf(&s, "\n");
  }
  const auto& z = r.zone;
  const Eigen::Vector3d t = z.polygon_from_camera.translation();
  Appendf(&s, "camera at (%.4f, %.4f, %.4f) m in the polygon; %zu tags used, RMS %.4f px, %.3f mm; calibration %s\n", t.x(),
          t.y(), t.z(), z.tags_used.size(), z.residual_px, z.residual_mm, z.calibration_id.c_str());
  if (!z.polygon_from_image) Appendf(&s, "note: fewer than 4 floor tags: no floor homography for --mapping homography\n");
  if (!r.lens.reason.empty()) Appendf(&s, "%s\n", r.lens.reason.c_str());
  if (r.lens.tried) {
    Appendf(&s, "%-4s %16s %16s %12s %12s %12s  %s\n", "lens", "camera_file", "refined", "moved", "prior_sigma", "post_sigma", "");
    for (const auto& p : r.lens.parameters) {
      const bool big = p.prior_sigma > 0 && std::abs(p.after - p.before) > p.prior_sigma;
      Appendf(&s, "%-4s %16.8g %16.8g %12.4g %12.4g %12.4g  %s\n", p.name.c_str(), p.before, p.after, p.after - p.before, p.prior_sigma,
              p.posterior_sigma, big ? "moved more than its prior sigma" : "");
    }
    const auto& h = r.lens.held_out;
    Appendf(&s, "held out: %d tags, each scored by a fit to the other folds: camera file's lens %.4f px %.3f mm, refined lens %.4f px %.3f mm\n",
            h.tags, h.prior_px, h.prior_mm, h.refined_px, h.refined_mm);
  }
  if (z.floor_sigma_mm > 0) {
    Appendf(&s, "floor uncertainty (1 sigma, from the %s): %.3f mm at the view's centre, %.3f mm at its worst corner\n",
            r.lens.applied ? "pose and lens fit" : "pose fit, lens as given", z.floor_sigma_mm, z.floor_sigma_worst_mm);
  }
  if (r.frames > 1) {
    Appendf(&s, "pooled %d frames", r.frames);
    std::string partial;
    for (const auto& [id, n] : r.frames_seen) {
      if (n < r.frames) Appendf(&partial, " %d (%d/%d)", id, n, r.frames);
    }
    Appendf(&s, "%s%s\n", partial.empty() ? "; every tag seen on all of them" : "; tags seen on only some:", partial.c_str());
  }
  auto ids = [](const std::vector<int>& v) {
    std::string t;
    for (int id : v) Appendf(&t, " %d", id);
    return t;
  };
  if (r.unseen.in_view.empty() && r.unseen.out_of_view.empty()) {
    Appendf(&s, "surveyed tags never seen: none\n");
  } else {
    Appendf(&s, "surveyed tags never seen: %zu in the view (hidden or undetectable):%s; %zu outside the view:%s\n",
            r.unseen.in_view.size(), r.unseen.in_view.empty() ? " none" : ids(r.unseen.in_view).c_str(),
            r.unseen.out_of_view.size(), r.unseen.out_of_view.empty() ? " none" : ids(r.unseen.out_of_view).c_str());
  }
  return s;
}

int RunZone(const ZoneOptions& o) {
  std::string why;
  if (!o.Check(&why)) throw std::invalid_argument(why);
  BE_LOG_INFO("birdseye-calib zone: {}", ToString(o));
  const geometry::CameraModel camera = geometry::LoadCamera(o.camera);
  const field::FieldLayout layout = field::LoadFieldLayout(o.field);
  auto check_size = [&](const cv::Mat& gray, const std::string& what) {
    if (gray.cols != camera.width || gray.rows != camera.height) {
      throw util::ConfigError(o.camera, "image_width, image_height",
                              "camera is calibrated for " + std::to_string(camera.width) + "x" + std::to_string(camera.height) +
                                  " but " + what + " is " + std::to_string(gray.cols) + "x" + std::to_string(gray.rows));
    }
  };
  cv::Mat gray;  // the image, or the last live frame (for the overlay)
  std::vector<FrameObservation> frames;
  if (o.node.empty()) {
    gray = ReadGray(o.image);
    check_size(gray, o.image);
    frames.push_back(ObserveFrame(camera, layout, gray, o.calib));
  } else {
    remote::CameraClient client({o.node, o.timeout_s});
    uint64_t after = 0;
    for (int i = 0; i < o.frames; ++i) {
      auto frame = client.Grab(after, &why);
      if (!frame) throw util::ConfigError(o.node, "", "--node: " + why);
      check_size(frame->gray, "frame " + std::to_string(frame->seq) + " from " + o.node);
      after = frame->seq;
      gray = frame->gray;
      frames.push_back(ObserveFrame(camera, layout, gray, o.calib));
      std::string ids;
      for (const auto& t : frames.back().observed) Appendf(&ids, " %d", t.id);
      std::printf("[%d/%d] %s frame %llu: %zu known tags%s\n", i + 1, o.frames, frame->node_id.c_str(),
                  static_cast<unsigned long long>(frame->seq), frames.back().observed.size(), ids.c_str());
      std::fflush(stdout);
    }
  }
  ZoneCalibOptions calib = o.calib;
  calib.refine_lens = o.refine_lens == "off"  ? ZoneCalibOptions::RefineLens::kOff
                      : o.refine_lens == "on" ? ZoneCalibOptions::RefineLens::kOn
                                              : ZoneCalibOptions::RefineLens::kAuto;
  const auto r = CalibrateZoneFromFrames(camera, layout, frames, calib, &why);
  if (!r) throw util::ConfigError(o.node.empty() ? o.image : o.node, "", "zone registration failed: " + why);
  std::fputs(ZoneReport(*r).c_str(), stdout);
  vision::SaveZone(o.out, r->zone);
  std::printf("wrote %s\n", o.out.c_str());
  if (!o.overlay.empty()) {
    if (!cv::imwrite(o.overlay, DrawOverlay(gray, layout, *r))) throw util::ConfigError(o.overlay, "", "cannot write image");
    std::printf("wrote %s\n", o.overlay.c_str());
  }
  return 0;
}

namespace {

// A comma-separated list of paths, empty items refused.
std::vector<std::string> PathList(const std::string& option, const std::string& list) {
  std::vector<std::string> out = util::SplitLine(list, util::Split::kComma);
  for (const auto& p : out) {
    if (p.empty()) throw std::invalid_argument(option + ": empty item in the list '" + list + "'");
  }
  return out;
}

}  // namespace

bool SurveyCommandOptions::Check(std::string* why) const {
  auto fail = [why](const std::string& reason) { return util::Reject(why, reason); };
  if (field.empty()) return fail("--field must name a field layout file");
  if (zones.empty()) return fail("--zones must name the zone files, comma-separated");
  if (images.empty() == node.empty()) {
    return fail("--images or --node: give exactly one (per zone an image or folder of frames, or its node's --serve endpoint)");
  }
  if (!node.empty()) {
    for (const auto& endpoint : util::SplitLine(node, util::Split::kComma)) {
      if (!remote::CameraClientOptions{endpoint, timeout_s}.Check(why)) return false;  // --node, --timeout
    }
    if (frames < 1 || frames > 1000) return fail("--frames must be within [1, 1000], got " + std::to_string(frames));
  }
  if (out.empty()) return fail("--out must name the surveyed field file to write");
  if (!(survey.huber_px > 0 && survey.huber_px <= 50)) return fail("--huber-px must be within (0, 50] px, got " + Num(survey.huber_px));
  if (!(survey.flag_min_mm >= 0 && survey.flag_min_mm <= 1000)) {
    return fail("--flag-mm must be within [0, 1000] mm, got " + Num(survey.flag_min_mm));
  }
  if (!(detector.decimate >= 1 && detector.decimate <= 16)) {
    return fail("--decimate must be within [1, 16] (1: full resolution), got " + Num(detector.decimate));
  }
  return survey.Check(why) && detector.Check(why);
}

std::string ToString(const SurveyCommandOptions& o) {
  std::ostringstream s;
  s << "field=" << o.field << " zones=" << o.zones;
  if (o.node.empty()) {
    s << " images=" << o.images;
  } else {
    s << " node=" << o.node << " frames=" << o.frames << " timeout=" << o.timeout_s;
  }
  s << " anchors=" << (o.anchors.empty() ? "(every surveyed tag)" : o.anchors)
    << " distances=" << (o.distances.empty() ? "(none)" : o.distances) << " out=" << o.out
    << " zones-out=" << (o.zones_out.empty() ? "(none)" : o.zones_out) << " huber-px=" << o.survey.huber_px
    << " flag-mm=" << o.survey.flag_min_mm << " decimate=" << o.detector.decimate;
  return s.str();
}

std::vector<TagDistance> LoadTagDistances(const std::string& path) {
  const util::DelimitedFile file = util::ReadDelimited(path, {util::Split::kWhitespace, '#', -1}, "distances file");
  std::vector<TagDistance> out;
  for (const auto& row : file.rows) {
    if (row.cells.size() < 3 || row.cells.size() > 4) {
      throw util::ConfigError(path, row.Where(), "expected ID ID METRES [SIGMA_M], got '" + row.text + "'");
    }
    TagDistance d;
    const double a = util::NumberCell(file, row, 0, "ID"), b = util::NumberCell(file, row, 1, "ID");
    if (a != std::floor(a) || b != std::floor(b)) throw util::ConfigError(path, row.Where(), "tag ids are whole numbers");
    d.a = static_cast<int>(a);
    d.b = static_cast<int>(b);
    d.metres = util::NumberCell(file, row, 2, "METRES");
    if (row.cells.size() == 4) d.sigma_m = util::NumberCell(file, row, 3, "SIGMA_M");
    if (!(d.metres > 0) || !(d.sigma_m > 0)) throw util::ConfigError(path, row.Where(), "METRES and SIGMA_M must be positive");
    if (d.a == d.b) throw util::ConfigError(path, row.Where(), "a distance needs two different tags");
    out.push_back(d);
  }
  return out;
}

std::string SurveyReport(const SurveyResult& r) {
  std::string s;
  Appendf(&s, "%-5s %9s %9s %8s %9s %-9s %8s  %s\n", "tag", "x_m", "y_m", "yaw_deg", "sigma_mm", "status", "off_mm", "cameras");
  for (const auto& t : r.tags) {
    std::string cams;
    for (const auto& c : t.cameras) cams += (cams.empty() ? "" : ",") + c;
    char off[32] = "-";
    if (t.compared) std::snprintf(off, sizeof(off), "%.2f", t.disagreement_mm);
    if (t.status == TagStatus::kUnsolved && !t.tag.surveyed) {
      Appendf(&s, "%-5d %9s %9s %8s %9s %-9s %8s  %s\n", t.id, "?", "?", "?", "-", ToString(t.status).c_str(), off,
              cams.empty() ? "(none)" : cams.c_str());
      continue;
    }
    Appendf(&s, "%-5d %9.4f %9.4f %8.3f %9.3f %-9s %8s  %s\n", t.id, t.tag.x, t.tag.y, t.tag.yaw * 180 / M_PI, t.tag.sigma_mm,
            ToString(t.status).c_str(), off, cams.empty() ? "(none)" : cams.c_str());
  }
  Appendf(&s, "%-8s %9s %9s %9s %9s %9s %8s %5s  %s\n", "camera", "x_m", "y_m", "z_m", "sigma_mm", "sigma_deg", "rms_px", "tags",
          "moved_mm (vs zone file)");
  for (const auto& c : r.cameras) {
    if (!c.connected) {
      Appendf(&s, "%-8s %s (%d tags seen)\n", c.name.c_str(), "not connected to an anchor: not solved", c.tags_seen);
      continue;
    }
    const Eigen::Vector3d p = c.polygon_from_camera.translation();
    char moved[32] = "-";
    if (c.hint_shift_mm) std::snprintf(moved, sizeof(moved), "%.1f", *c.hint_shift_mm);
    Appendf(&s, "%-8s %9.4f %9.4f %9.4f %9.3f %9.4f %8.4f %5d  %s\n", c.name.c_str(), p.x(), p.y(), p.z(), c.sigma_mm, c.sigma_deg,
            c.rms_px, c.tags_seen, moved);
  }
  Appendf(&s, "RMS %.4f px over %d corners, %d iterations; anchors", r.rms_px, r.corners, r.iterations);
  for (int a : r.anchors) Appendf(&s, " %d", a);
  Appendf(&s, "\n");
  for (const auto& g : r.groups) {
    std::string names;
    for (const auto& n : g.cameras) names += (names.empty() ? "" : " ") + n;
    std::string anchors;
    for (int a : g.anchors) anchors += " " + std::to_string(a);
    Appendf(&s, "cameras tied by shared tags: %s; anchors:%s%s\n", names.c_str(), anchors.empty() ? " none" : anchors.c_str(),
            g.anchors.size() == 1 ? " (one anchor only: its yaw alone holds these zones' rotation; add a tag two groups share or an anchor)"
                                  : "");
  }
  if (!r.unconnected.empty()) {
    Appendf(&s, "warning: zones not connected to an anchor (no chain of shared tags), not solved:");
    for (const auto& n : r.unconnected) Appendf(&s, " %s", n.c_str());
    Appendf(&s, "\n");
  }
  if (!r.never_seen.empty()) {
    Appendf(&s, "warning: floor tags no camera saw:");
    for (int id : r.never_seen) Appendf(&s, " %d", id);
    Appendf(&s, "\n");
  }
  for (const auto& t : r.tags) {
    if (t.status == TagStatus::kFlagged) {
      Appendf(&s, "FLAGGED: tag %d is %.1f mm from its hand-surveyed position (sigma %.2f mm): a typo in the survey? "
                  "The views' position is written.\n", t.id, t.disagreement_mm, t.disagreement_sigma_mm);
    }
  }
  return s;
}

int RunSurvey(const SurveyCommandOptions& o) {
  std::string why;
  if (!o.Check(&why)) throw std::invalid_argument(why);
  BE_LOG_INFO("birdseye-calib survey: {}", ToString(o));
  const field::FieldLayout layout = field::LoadFieldLayout(o.field, field::Unsurveyed::kAllow);
  const bool live = !o.node.empty();
  const std::string source_flag = live ? "--node" : "--images";
  const std::vector<std::string> zone_files = PathList("--zones", o.zones),
                                  sources = PathList(source_flag, live ? o.node : o.images);
  if (zone_files.size() != sources.size()) {
    throw std::invalid_argument(source_flag + " must give one " + (live ? "node endpoint" : "image or folder") +
                                " per --zones file: " + std::to_string(zone_files.size()) + " zones, " +
                                std::to_string(sources.size()) + (live ? " nodes" : " images"));
  }
  SurveyOptions survey = o.survey;
  if (!o.anchors.empty()) survey.anchors = util::ParseIntList("--anchors", o.anchors);
  const std::vector<TagDistance> distances = o.distances.empty() ? std::vector<TagDistance>{} : LoadTagDistances(o.distances);
  const vision::TagDetector detector(o.detector);
  const vision::CornerRefinerOptions refiner;
  std::vector<SurveyCamera> cameras;
  std::vector<vision::Zone> zones;
  for (size_t i = 0; i < zone_files.size(); ++i) {
    const vision::Zone zone = vision::LoadZone(zone_files[i]);
    SurveyCamera cam;
    cam.name = zone.name;
    cam.camera = zone.camera;
    cam.polygon_from_camera_hint = zone.polygon_from_camera;
    auto observe = [&](const cv::Mat& gray, const std::string& what) {
      if (gray.cols != zone.camera.width || gray.rows != zone.camera.height) {
        throw util::ConfigError(zone_files[i], "camera", "camera is calibrated for " + std::to_string(zone.camera.width) + "x" +
                                                             std::to_string(zone.camera.height) + " but " + what + " is " +
                                                             std::to_string(gray.cols) + "x" + std::to_string(gray.rows));
      }
      cam.frames.push_back(ObserveFloorTags(gray, zone.camera, layout, detector, refiner));
      return cam.frames.back().size();
    };
    size_t tags = 0;
    if (live) {
      remote::CameraClient client({sources[i], o.timeout_s});
      uint64_t after = 0;
      for (int f = 0; f < o.frames; ++f) {
        auto frame = client.Grab(after, &why);
        if (!frame) throw util::ConfigError(sources[i], "", "--node: " + why);
        after = frame->seq;
        const size_t seen = observe(frame->gray, "frame " + std::to_string(frame->seq) + " from " + sources[i]);
        tags += seen;
        std::printf("[%d/%d] %s (%s) frame %llu: %zu floor tags\n", f + 1, o.frames, cam.name.c_str(), frame->node_id.c_str(),
                    static_cast<unsigned long long>(frame->seq), seen);
        std::fflush(stdout);
      }
    } else {
      const std::vector<std::string> files =
          fs::is_directory(sources[i]) ? ListImages(sources[i]) : std::vector<std::string>{sources[i]};
      for (const auto& f : files) tags += observe(ReadGray(f), f);
    }
    std::printf("%s: %zu frames, %zu floor tag views\n", cam.name.c_str(), cam.frames.size(), tags);
    cameras.push_back(std::move(cam));
    zones.push_back(zone);
  }
  std::fflush(stdout);
  const auto r = SurveyFloor(layout, cameras, distances, survey, &why);
  if (!r) throw util::ConfigError(o.field, "", "survey failed: " + why);
  std::fputs(SurveyReport(*r).c_str(), stdout);
  field::SaveFieldLayout(o.out, r->layout);
  std::printf("wrote %s\n", o.out.c_str());
  if (!o.zones_out.empty()) {
    fs::create_directories(o.zones_out);
    for (size_t i = 0; i < cameras.size(); ++i) {
      if (!r->cameras[i].connected) continue;
      std::vector<vision::ObservedTag> seen;
      for (const auto& f : cameras[i].frames) seen.insert(seen.end(), f.begin(), f.end());
      const auto reg = vision::RegisterCamera(cameras[i].camera, r->layout, seen, {}, &why);
      if (!reg) {
        std::printf("warning: %s: not re-registered on the surveyed field: %s\n", cameras[i].name.c_str(), why.c_str());
        continue;
      }
      const vision::Zone z = vision::WithRegistration(zones[i], *reg);
      const std::string path = (fs::path(o.zones_out) / fs::path(zone_files[i]).filename()).string();
      vision::SaveZone(path, z);
      std::printf("wrote %s (%zu tags, RMS %.4f px)\n", path.c_str(), z.tags_used.size(), z.residual_px);
    }
  }
  return 0;
}

}  // namespace birdseye::calib
