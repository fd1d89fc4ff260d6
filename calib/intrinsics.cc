#include "calib/intrinsics.h"
#include "core/util/config_error.h"

#include <algorithm>
#include <cmath>
#include <regex>

#include <opencv2/aruco/charuco.hpp>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

namespace birdseye::calib {

bool BoardOptions::Check(std::string* why) const {
  auto fail = [why](const std::string& reason) { return util::Reject(why, reason); };
  if (cols < 2 || rows < 2) return fail("board cols and rows must be at least 2");
  if (!(square > 0)) return fail("board square must be positive");
  if (kind == Kind::kCharuco && !(marker > 0 && marker < square)) return fail("ChArUco marker must be positive and smaller than the square");
  if (dictionary < 0 || dictionary > 20) return fail("unknown ArUco dictionary id");
  return true;
}

std::optional<int> ParseDictionary(const std::string& name) {
  static const std::regex kName("DICT_([4-7])X\\1_(50|100|250|1000)");
  std::smatch m;
  if (std::regex_match(name, m, kName)) {
    const int bits = std::stoi(m[1]);
    const int count = std::stoi(m[2]);
    const int index = count == 50 ? 0 : count == 100 ? 1 : count == 250 ? 2 : 3;
    return (bits - 4) * 4 + index;
  }
  if (name == "DICT_ARUCO_ORIGINAL") return 16;
  if (!name.empty() && std::all_of(name.begin(), name.end(), ::isdigit)) return std::stoi(name);
  return std::nullopt;
}

std::optional<ViewCorners> DetectBoard(const cv::Mat& gray, const BoardOptions& board, std::string* why) {
  ViewCorners v;
  if (board.kind == BoardOptions::Kind::kChessboard) {
    const cv::Size pattern(board.cols, board.rows);
    std::vector<cv::Point2f> corners;
    // The classic detector with sub-pixel refinement first: it reproduces the published
    // reference calibrations; the sector-based detector is the fallback for hard views.
    bool found = cv::findChessboardCorners(gray, pattern, corners,
                                           cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_NORMALIZE_IMAGE);
    if (found) {
      cv::cornerSubPix(gray, corners, cv::Size(5, 5), cv::Size(-1, -1),
                       cv::TermCriteria(cv::TermCriteria::EPS | cv::TermCriteria::COUNT, 50, 1e-4));
    } else {
      found = cv::findChessboardCornersSB(gray, pattern, corners,
                                          cv::CALIB_CB_NORMALIZE_IMAGE | cv::CALIB_CB_EXHAUSTIVE | cv::CALIB_CB_ACCURACY);
    }
    if (!found) {
      if (why) *why = "no " + std::to_string(board.cols) + "x" + std::to_string(board.rows) + " chessboard (inner corners) found";
      return std::nullopt;
    }
    v.image = corners;
    for (int j = 0; j < board.rows; ++j) {
      for (int i = 0; i < board.cols; ++i) v.object.emplace_back(i * board.square, j * board.square, 0.f);
    }
    return v;
  }
  const auto dict = cv::aruco::getPredefinedDictionary(board.dictionary);
  const auto charuco = cv::aruco::CharucoBoard::create(board.cols, board.rows, static_cast<float>(board.square),
                                                       static_cast<float>(board.marker), dict);
  std::vector<std::vector<cv::Point2f>> marker_corners, rejected;
  std::vector<int> marker_ids;
  auto params = cv::aruco::DetectorParameters::create();
  params->cornerRefinementMethod = cv::aruco::CORNER_REFINE_SUBPIX;
  cv::aruco::detectMarkers(gray, dict, marker_corners, marker_ids, params, rejected);
  if (marker_ids.size() < 2) {
    if (why) *why = "fewer than 2 ArUco markers of the board found";
    return std::nullopt;
  }
  std::vector<cv::Point2f> corners;
  std::vector<int> ids;
  cv::aruco::interpolateCornersCharuco(marker_corners, marker_ids, gray, charuco, corners, ids);
  if (ids.size() < 6) {
    if (why) *why = "only " + std::to_string(ids.size()) + " ChArUco corners found (need 6)";
    return std::nullopt;
  }
  v.image = corners;
  for (int id : ids) v.object.push_back(charuco->chessboardCorners[id]);
  return v;
}

namespace {

double ViewRms(const ViewCorners& v, const geometry::CameraModel& cam, const cv::Mat& rvec, const cv::Mat& tvec) {
  std::vector<cv::Point2f> projected;
  if (cam.model == geometry::LensModel::kFisheye) {
    std::vector<cv::Point3d> obj(v.object.begin(), v.object.end());
    std::vector<cv::Point2d> p;
    cv::fisheye::projectPoints(obj, p, rvec, tvec, cam.CameraMatrix(), cam.DistCoeffs());
    projected.assign(p.begin(), p.end());
  } else {
    cv::projectPoints(v.object, rvec, tvec, cam.CameraMatrix(), cam.DistCoeffs(), projected);
  }
  double sum = 0;
  for (size_t i = 0; i < projected.size(); ++i) {
    const cv::Point2f d = projected[i] - v.image[i];
    sum += d.dot(d);
  }
  return std::sqrt(sum / projected.size());
}

std::optional<IntrinsicsResult> CalibrateOnce(const std::vector<ViewCorners>& views, cv::Size size,
                                              geometry::LensModel model, std::string* why) {
  IntrinsicsResult r;
  std::vector<cv::Mat> rvecs, tvecs;
  cv::Mat k, d;
  try {
    if (model == geometry::LensModel::kFisheye) {
      std::vector<std::vector<cv::Point3d>> obj;
      std::vector<std::vector<cv::Point2d>> img;
      for (const auto& v : views) {
        obj.emplace_back(v.object.begin(), v.object.end());
        img.emplace_back(v.image.begin(), v.image.end());
      }
      const cv::TermCriteria term(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 200, 1e-12);
      int flags = cv::fisheye::CALIB_RECOMPUTE_EXTRINSIC | cv::fisheye::CALIB_FIX_SKEW | cv::fisheye::CALIB_CHECK_COND;
      try {
        cv::fisheye::calibrate(obj, img, size, k, d, rvecs, tvecs, flags, term);
      } catch (const cv::Exception&) {
        flags &= ~cv::fisheye::CALIB_CHECK_COND;
        cv::fisheye::calibrate(obj, img, size, k, d, rvecs, tvecs, flags, term);
      }
    } else {
      std::vector<std::vector<cv::Point3f>> obj;
      std::vector<std::vector<cv::Point2f>> img;
      for (const auto& v : views) {
        obj.push_back(v.object);
        img.push_back(v.image);
      }
      cv::calibrateCamera(obj, img, size, k, d, rvecs, tvecs, 0,
                          cv::TermCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 100, 1e-12));
    }
  } catch (const cv::Exception& e) {
    if (why) *why = std::string("OpenCV calibration failed: ") + e.err;
    return std::nullopt;
  }
  r.camera = geometry::CameraModel::FromOpenCv(model, k, d, size.width, size.height);
  double sum = 0;
  size_t n = 0;
  for (size_t i = 0; i < views.size(); ++i) {
    const double e = ViewRms(views[i], r.camera, rvecs[i], tvecs[i]);
    r.view_rms_px.emplace_back(views[i].name, e);
    sum += e * e * views[i].image.size();
    n += views[i].image.size();
  }
  r.rms_px = std::sqrt(sum / n);
  return r;
}

}  // namespace

std::optional<IntrinsicsResult> CalibrateIntrinsics(const std::vector<ViewCorners>& input, cv::Size size,
                                                    geometry::LensModel model, std::string* why) {
  std::vector<ViewCorners> views = input;
  std::vector<std::pair<std::string, std::string>> rejected;
  for (int round = 0; round < 3; ++round) {
    if (views.size() < 3) {
      if (why) *why = "only " + std::to_string(views.size()) + " usable views (need at least 3)";
      return std::nullopt;
    }
    auto r = CalibrateOnce(views, size, model, why);
    if (!r) return std::nullopt;
    std::vector<double> errors;
    for (const auto& [name, e] : r->view_rms_px) errors.push_back(e);
    std::nth_element(errors.begin(), errors.begin() + errors.size() / 2, errors.end());
    const double median = errors[errors.size() / 2];
    std::vector<ViewCorners> kept;
    for (size_t i = 0; i < views.size(); ++i) {
      const double e = r->view_rms_px[i].second;
      if (e > 3 * median && e > 1.0) {
        char text[96];
        std::snprintf(text, sizeof(text), "reprojection RMS %.2f px is an outlier (median %.2f px)", e, median);
        rejected.emplace_back(views[i].name, text);
      } else {
        kept.push_back(views[i]);
      }
    }
    if (kept.size() == views.size() || kept.size() < 3) {
      r->rejected = rejected;
      // Coverage of a 4 x 4 grid over the image by the corners of the views used.
      bool covered[4][4] = {};
      for (const auto& v : views) {
        for (const auto& p : v.image) {
          const int cx = std::clamp(static_cast<int>(4 * p.x / size.width), 0, 3);
          const int cy = std::clamp(static_cast<int>(4 * p.y / size.height), 0, 3);
          covered[cy][cx] = true;
        }
      }
      for (int y = 0; y < 4; ++y) {
        for (int x = 0; x < 4; ++x) {
          if (covered[y][x]) continue;
          ++r->uncovered_cells;
          r->uncovered += (r->uncovered.empty() ? "" : ", ") + std::string("row ") + std::to_string(y + 1) +
                          " col " + std::to_string(x + 1);
        }
      }
      return r;
    }
    views = kept;
  }
  if (why) *why = "calibration did not settle after dropping outlier views";
  return std::nullopt;
}

}  // namespace birdseye::calib
