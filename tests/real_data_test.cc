// Golden tests on real photographs from ../shared/data/real (see its README for provenance and
// the facts asserted here). Each test skips when the folder is absent.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>

#include "calib/intrinsics.h"
#include "core/field/field_layout.h"
#include "core/vision/registration.h"
#include "core/vision/tag_detector.h"
#include "tests/real_data.h"
#include "tests/scene_scoring.h"

namespace birdseye {
namespace {

namespace fs = std::filesystem;

// "id, (x y), (x y), (x y), (x y)" lines, in libapriltag's pixel convention.
struct GoldenTag {
  int id;
  std::array<Eigen::Vector2d, 4> corners;
};
std::vector<GoldenTag> ReadCornerFile(const std::string& path) {
  std::ifstream in(path);
  std::vector<GoldenTag> tags;
  std::string line;
  while (std::getline(in, line)) {
    for (char& c : line) {
      if (c == ',' || c == '(' || c == ')') c = ' ';
    }
    std::istringstream s(line);
    GoldenTag t;
    if (!(s >> t.id)) continue;
    for (auto& c : t.corners) s >> c.x() >> c.y();
    tags.push_back(t);
  }
  return tags;
}

// Golden corners are in libapriltag's convention; birdseye reports OpenCV's.
Eigen::Vector2d ToOpenCv(const Eigen::Vector2d& p) {
  return p - Eigen::Vector2d::Constant(vision::kLibapriltagPixelShift);
}

TEST(VispPhoto, CornersWithinATenthOfAPixelAndPosesWithinOneMillimetre) {
  BE_REQUIRE_REAL_DATA(dir, "visp-apriltag");
  const cv::Mat gray = cv::imread(dir + "/AprilTag.png", cv::IMREAD_GRAYSCALE);
  ASSERT_FALSE(gray.empty());
  vision::TagDetectorOptions options;  // decimate 1, as the reference
  const auto detections = vision::TagDetector(options).Detect(gray);
  const auto golden = ReadCornerFile(dir + "/ground_truth_detection.xy.txt");
  ASSERT_EQ(golden.size(), 12u);
  ASSERT_EQ(detections.size(), 12u);
  // Intrinsics as given, moved to OpenCV's pixel convention like the corners.
  geometry::CameraModel cam;
  cam.width = 640;
  cam.height = 480;
  cam.fx = 615.1674805;
  cam.fy = 615.1675415;
  cam.cx = 312.1889954 - vision::kLibapriltagPixelShift;
  cam.cy = 243.4373779 - vision::kLibapriltagPixelShift;
  // Truth poses: "36h11_id:_N" then tx ty tz and axis-angle, camera_from_tag in ViSP's tag frame,
  // which is birdseye's (x right, y up as printed, z out of the face).
  std::map<int, std::array<double, 6>> truth;
  std::ifstream pose_file(dir + "/ground_truth_pose.txt");
  std::string header;
  while (pose_file >> header) {
    const int id = std::stoi(header.substr(header.rfind('_') + 1));
    auto& p = truth[id];
    for (double& v : p) pose_file >> v;
  }
  ASSERT_EQ(truth.size(), 12u);
  double worst_px = 0, worst_mm = 0, worst_deg = 0;
  for (const auto& g : golden) {
    const auto it = std::find_if(detections.begin(), detections.end(), [&](const auto& d) { return d.id == g.id; });
    ASSERT_NE(it, detections.end()) << "tag " << g.id;
    for (int k = 0; k < 4; ++k) worst_px = std::max(worst_px, (it->corners[k] - ToOpenCv(g.corners[k])).norm());
    std::vector<Eigen::Vector3d> pts;
    std::vector<Eigen::Vector2d> px;
    for (int k = 0; k < 4; ++k) {
      pts.push_back(field::TagCornersInTag(0.053)[k]);
      px.push_back(it->corners[k]);
    }
    const auto& t = truth[g.id];
    const geometry::Isometry3 expected = geometry::FromRvecTvec({t[3], t[4], t[5]}, {t[0], t[1], t[2]});
    // Start away from the truth (10 cm, a few degrees) so the solver, not the start, decides.
    geometry::Isometry3 start = expected;
    start.translation() += Eigen::Vector3d(0.05, -0.05, 0.08);
    start.linear() = Eigen::AngleAxisd(0.1, Eigen::Vector3d::UnitX()).toRotationMatrix() * start.linear();
    const geometry::Isometry3 got = vision::RefinePose(cam, pts, px, start);
    worst_mm = std::max(worst_mm, 1000 * (got.translation() - expected.translation()).norm());
    worst_deg = std::max(worst_deg, Eigen::AngleAxisd(got.linear() * expected.linear().transpose()).angle() * 180 / M_PI);
  }
  std::printf("ViSP: worst corner %.4f px, worst position %.4f mm, worst rotation %.4f deg\n", worst_px, worst_mm, worst_deg);
  EXPECT_LT(worst_px, 0.1);
  EXPECT_LT(worst_mm, 1.0);
  EXPECT_LT(worst_deg, 0.5);
}

TEST(SwarmathonPhotos, AllFortySevenSmallTagsAtDecimateOne) {
  BE_REQUIRE_REAL_DATA(dir, "apriltag-swarmathon");
  vision::TagDetectorOptions options;
  options.decimate = 1;
  options.refine_edges = false;
  options.min_decision_margin = 0;  // the reference kept every decode
  options.max_hamming = 2;
  const vision::TagDetector detector(options);
  int images = 0, total_golden = 0, total_matched = 0;
  for (const auto& e : fs::directory_iterator(dir)) {
    if (e.path().extension() != ".jpg") continue;
    ++images;
    const auto golden = ReadCornerFile(fs::path(e.path()).replace_extension(".txt").string());
    const auto found = detector.Detect(cv::imread(e.path().string(), cv::IMREAD_GRAYSCALE));
    int matched = 0;
    double worst = 0;
    for (const auto& g : golden) {
      Eigen::Vector2d centre = Eigen::Vector2d::Zero();
      for (const auto& c : g.corners) centre += ToOpenCv(c) / 4;
      for (const auto& d : found) {
        if ((d.center - centre).norm() > 3) continue;
        ++matched;
        for (int k = 0; k < 4; ++k) worst = std::max(worst, (d.corners[k] - ToOpenCv(g.corners[k])).norm());
        break;
      }
    }
    std::printf("%s: %d of %zu golden tags, worst corner %.3f px\n", e.path().filename().c_str(), matched, golden.size(), worst);
    total_golden += golden.size();
    total_matched += matched;
    EXPECT_LT(worst, 0.2) << e.path();
  }
  EXPECT_EQ(images, 3);
  EXPECT_EQ(total_golden, 47);
  EXPECT_EQ(total_matched, 47);
}

std::vector<calib::ViewCorners> DetectViews(const std::string& dir, const calib::BoardOptions& board, cv::Size* size) {
  std::vector<calib::ViewCorners> views;
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(dir)) {
    if (e.path().extension() == ".png" || e.path().extension() == ".jpg") files.push_back(e.path());
  }
  std::sort(files.begin(), files.end());
  for (const auto& f : files) {
    const cv::Mat gray = cv::imread(f.string(), cv::IMREAD_GRAYSCALE);
    *size = gray.size();
    std::string why;
    auto v = calib::DetectBoard(gray, board, &why);
    if (v) {
      v->name = f.filename().string();
      views.push_back(*v);
    }
  }
  return views;
}

TEST(LifecamChessboard, FocalLengthsWithinOnePercentOfTheReference) {
  BE_REQUIRE_REAL_DATA(dir, "lifecam-chessboard-480");
  calib::BoardOptions board;
  board.cols = 10;
  board.rows = 10;
  board.square = 0.0254;
  cv::Size size;
  const auto views = DetectViews(dir, board, &size);
  EXPECT_GE(views.size(), 12u);
  std::string why;
  const auto r = calib::CalibrateIntrinsics(views, size, geometry::LensModel::kPinhole, &why);
  ASSERT_TRUE(r) << why;
  std::printf("lifecam: %zu views, rms %.3f, fx %.2f fy %.2f cx %.2f cy %.2f\n", r->view_rms_px.size(), r->rms_px,
              r->camera.fx, r->camera.fy, r->camera.cx, r->camera.cy);
  EXPECT_NEAR(r->camera.fx / 704.7, 1.0, 0.01);
  EXPECT_NEAR(r->camera.fy / 703.1, 1.0, 0.01);
  EXPECT_LT(r->rms_px, 1.0);
}

TEST(OpencvCharuco, FocalLengthsWithinTwoPercentOfThePublishedResult) {
  BE_REQUIRE_REAL_DATA(dir, "opencv-charuco");
  calib::BoardOptions board;
  board.kind = calib::BoardOptions::Kind::kCharuco;
  board.cols = 5;
  board.rows = 7;
  board.square = 0.04;
  board.marker = 0.02;
  board.dictionary = *calib::ParseDictionary("DICT_6X6_250");
  cv::Size size;
  const auto views = DetectViews(dir, board, &size);
  EXPECT_EQ(views.size(), 4u);
  std::string why;
  const auto r = calib::CalibrateIntrinsics(views, size, geometry::LensModel::kPinhole, &why);
  ASSERT_TRUE(r) << why;
  std::printf("charuco: %zu views, rms %.3f, fx %.2f fy %.2f cx %.2f cy %.2f\n", r->view_rms_px.size(), r->rms_px,
              r->camera.fx, r->camera.fy, r->camera.cx, r->camera.cy);
  EXPECT_NEAR(r->camera.fx / 452.51, 1.0, 0.02);
  EXPECT_NEAR(r->camera.fy / 456.77, 1.0, 0.02);
}

// FRC 2024: camera pose from wall tags with surveyed 3D poses.
TEST(Frc2024Field, CameraPoseFromWallTagsMatchesTheFolderNotes) {
  BE_REQUIRE_REAL_DATA(dir, "frc-2024-field");
  using nlohmann::json;
  const json intr = json::parse(std::ifstream(dir + "/lifecam_1280.json"));
  geometry::CameraModel cam;
  cam.width = 1280;
  cam.height = 720;
  const auto k = intr["cameraIntrinsics"]["data"].get<std::vector<double>>();
  cam.fx = k[0];
  cam.cx = k[2];
  cam.fy = k[4];
  cam.cy = k[5];
  cam.distortion = intr["cameraExtrinsics"]["data"].get<std::vector<double>>();  // misnamed upstream
  const json layout_json = json::parse(std::ifstream(dir + "/field-layout-2024.json"));
  field::FieldLayout layout;
  // FRC tag frame: X out of the face, Y to the viewer's right, Z up. birdseye's: x right, y up,
  // z out of the face. Columns: birdseye axes in FRC tag axes.
  Eigen::Matrix3d frc_from_ours;
  frc_from_ours << 0, 0, 1, 1, 0, 0, 0, 1, 0;
  for (const auto& t : layout_json["tags"]) {
    field::LandmarkTag l;
    l.id = t["ID"];
    l.size = 0.1651;
    const auto& tr = t["pose"]["translation"];
    const auto& q = t["pose"]["rotation"]["quaternion"];
    l.polygon_from_tag.translation() = Eigen::Vector3d(tr["x"], tr["y"], tr["z"]);
    l.polygon_from_tag.linear() =
        Eigen::Quaterniond(q["W"].get<double>(), q["X"].get<double>(), q["Y"].get<double>(), q["Z"].get<double>())
            .toRotationMatrix() * frc_from_ours;
    layout.landmarks.push_back(l);
  }
  vision::TagDetectorOptions det;
  const vision::TagDetector detector(det);
  const vision::CornerRefinerOptions refine;
  vision::RegistrationOptions reg_options;
  reg_options.inlier_px = 3.0;  // surveyed field tags are good to about a centimetre
  int solved = 0, amp_photos = 0;
  std::vector<double> heights;
  for (const auto& e : fs::directory_iterator(dir)) {
    if (e.path().extension() != ".jpg") continue;
    const cv::Mat gray = cv::imread(e.path().string(), cv::IMREAD_GRAYSCALE);
    std::vector<vision::ObservedTag> observed;
    for (const auto& d : detector.Detect(gray)) {
      const auto c = vision::RefineCorners(gray, cam, d, refine);
      if (c) observed.push_back({d.id, *c});
    }
    std::string why;
    const auto reg = vision::RegisterCamera(cam, layout, observed, reg_options, &why);
    const std::string name = e.path().stem().string();
    if (!reg) {
      std::printf("%s: %zu tags, no pose: %s\n", name.c_str(), observed.size(), why.c_str());
      continue;
    }
    ++solved;
    const Eigen::Vector3d p = reg->polygon_from_camera.translation();
    heights.push_back(p.z());
    std::string ids;
    for (const auto& t : reg->tags) ids += " " + std::to_string(t.id) + (t.inlier ? "" : "(out)");
    std::printf("%s: tags%s, rms %.2f px, camera (%.3f, %.3f, %.3f)\n", name.c_str(), ids.c_str(), reg->rms_px,
                p.x(), p.y(), p.z());
    EXPECT_LT(reg->rms_px, 2.0) << name;
    EXPECT_GT(p.z(), 0.40) << name;
    EXPECT_LT(p.z(), 0.85) << name;
    // Named distances to the amp wall (tags 5 and 6 at y = 8.204) and the speaker face.
    const auto inches = name.find("in") != std::string::npos ? name.substr(name.rfind('_') + 1) : "";
    if (name.rfind("Amp_", 0) == 0) {
      ++amp_photos;
      const double named = std::stod(inches) * 0.0254;
      EXPECT_NEAR(8.204 - p.y(), named, 0.15) << name;
    }
  }
  EXPECT_EQ(solved, 15);
  EXPECT_EQ(amp_photos, 2);
  std::sort(heights.begin(), heights.end());
  if (!heights.empty()) {
    const double median = heights[heights.size() / 2];
    std::printf("median camera height %.3f m over %d photos\n", median, solved);
    EXPECT_NEAR(median, 0.73, 0.08);
  }
}

}  // namespace
}  // namespace birdseye
