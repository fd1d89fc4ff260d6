#include "calib/commands.h"

#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "core/util/config_error.h"

namespace birdseye::calib {
namespace {

namespace fs = std::filesystem;

IntrinsicsOptions GoodIntrinsics() {
  IntrinsicsOptions o;
  o.images = "views";
  o.out = "camera.yaml";
  return o;
}

// Check fails and *why names `option` and `also`.
void ExpectRejected(const IntrinsicsOptions& o, const std::string& option, const std::string& also = "") {
  std::string why;
  EXPECT_FALSE(o.Check(&why)) << option;
  EXPECT_NE(why.find(option), std::string::npos) << why;
  EXPECT_NE(why.find(also), std::string::npos) << why;
}

TEST(IntrinsicsOptions, DefaultsWithFoldersPass) {
  std::string why;
  EXPECT_TRUE(GoodIntrinsics().Check(&why)) << why;
  IntrinsicsOptions charuco = GoodIntrinsics();
  charuco.board = "charuco";
  EXPECT_TRUE(charuco.Check(&why)) << why;
}

TEST(IntrinsicsOptions, EachBadOptionIsNamedWithItsRange) {
  IntrinsicsOptions o = GoodIntrinsics();
  o.board_geometry.square = -0.04;
  ExpectRejected(o, "--square", "(0, 1] m, got -0.04");
  o = GoodIntrinsics();
  o.board_geometry.cols = 1;
  ExpectRejected(o, "--cols", "2..100");
  o = GoodIntrinsics();
  o.board_geometry.rows = 0;
  ExpectRejected(o, "--rows", "2..100");
  o = GoodIntrinsics();
  o.model = "mei";
  ExpectRejected(o, "--model", "unknown lens model 'mei'");
  o = GoodIntrinsics();
  o.format = "xml";
  ExpectRejected(o, "--format", "opencv or ros");
  o = GoodIntrinsics();
  o.board = "circles";
  ExpectRejected(o, "--board", "'circles'");
  o = GoodIntrinsics();
  o.images = "";
  ExpectRejected(o, "--images");
  o = GoodIntrinsics();
  o.out = "";
  ExpectRejected(o, "--out");
  o = GoodIntrinsics();
  o.readout_time_s = 1.5;
  ExpectRejected(o, "--readout-time", "[0, 1] s (0: global shutter), got 1.5");
  o.readout_time_s = -0.01;
  ExpectRejected(o, "--readout-time", "got -0.01");
  o.readout_time_s = 0.025;
  std::string why;
  EXPECT_TRUE(o.Check(&why)) << why;
  EXPECT_EQ(ToString(o), "images=views out=camera.yaml board=chessboard cols=9 rows=6 square=0.04 model=pinhole format=opencv readout-time=0.025");
}

TEST(IntrinsicsOptions, CharucoNeedsAMarkerSmallerThanTheSquareAndAKnownDictionary) {
  IntrinsicsOptions o = GoodIntrinsics();
  o.board = "charuco";
  o.board_geometry.marker = o.board_geometry.square;
  ExpectRejected(o, "--marker", "(0, --square)");
  o.board_geometry.marker = 0.02;
  o.dictionary = "DICT_6X5_250";
  ExpectRejected(o, "--dictionary", "'DICT_6X5_250'");
  o.dictionary = "25";
  ExpectRejected(o, "--dictionary", "0..20");
  // A chessboard has no markers: the ChArUco settings are not looked at.
  o.board = "chessboard";
  EXPECT_TRUE(o.Check(nullptr));
}

TEST(BoardFor, KindAndDictionaryFromTheirNames) {
  IntrinsicsOptions o = GoodIntrinsics();
  o.board_geometry.cols = 7;
  EXPECT_EQ(BoardFor(o).kind, BoardOptions::Kind::kChessboard);
  EXPECT_EQ(BoardFor(o).cols, 7);
  o.board = "charuco";
  o.dictionary = "DICT_4X4_50";
  EXPECT_EQ(BoardFor(o).kind, BoardOptions::Kind::kCharuco);
  EXPECT_EQ(BoardFor(o).dictionary, 0);
  o.dictionary = "DICT_5X5_100";
  EXPECT_EQ(BoardFor(o).dictionary, 5);
}

TEST(IntrinsicsOptions, EchoNamesEveryOptionThatApplies) {
  IntrinsicsOptions o = GoodIntrinsics();
  EXPECT_EQ(ToString(o), "images=views out=camera.yaml board=chessboard cols=9 rows=6 square=0.04 model=pinhole format=opencv");
  o.board = "charuco";
  EXPECT_NE(ToString(o).find("marker=0.02 dictionary=DICT_6X6_250"), std::string::npos) << ToString(o);
}

TEST(ZoneOptions, EachBadOptionIsNamedWithItsRange) {
  ZoneOptions o;
  o.camera = "camera.yaml";
  o.field = "field.yaml";
  o.image = "floor.png";
  o.out = "zone.yaml";
  std::string why;
  EXPECT_TRUE(o.Check(&why)) << why;
  ZoneOptions bad = o;
  bad.calib.registration.inlier_px = 0;
  EXPECT_FALSE(bad.Check(&why));
  EXPECT_NE(why.find("--inlier-px must be within (0, 50] px, got 0"), std::string::npos) << why;
  bad = o;
  bad.calib.detector.decimate = 0.5;
  EXPECT_FALSE(bad.Check(&why));
  EXPECT_NE(why.find("--decimate"), std::string::npos) << why;
  bad = o;
  bad.calib.name = "";
  EXPECT_FALSE(bad.Check(&why));
  EXPECT_NE(why.find("--name"), std::string::npos) << why;
  bad = o;
  bad.image = "";
  EXPECT_FALSE(bad.Check(&why));
  EXPECT_NE(why.find("--image or --node: give exactly one"), std::string::npos) << why;
  bad.node = "tcp://pi-zone3:5560";
  EXPECT_TRUE(bad.Check(&why)) << why;
  bad.image = "floor.png";
  EXPECT_FALSE(bad.Check(&why));
  EXPECT_NE(why.find("exactly one"), std::string::npos) << why;
  bad.image = "";
  bad.frames = 0;
  EXPECT_FALSE(bad.Check(&why));
  EXPECT_NE(why.find("--frames must be within [1, 1000], got 0"), std::string::npos) << why;
  bad.frames = 30;
  bad.node = "pi-zone3:5560";
  EXPECT_FALSE(bad.Check(&why));
  EXPECT_NE(why.find("--node: expected tcp://HOST:PORT"), std::string::npos) << why;
  bad.node = "tcp://pi-zone3:5560";
  bad.timeout_s = 0;
  EXPECT_FALSE(bad.Check(&why));
  EXPECT_NE(why.find("--timeout"), std::string::npos) << why;
  // Options without a flag are checked too.
  bad = o;
  bad.calib.refiner.iterations = 0;
  EXPECT_FALSE(bad.Check(&why));
  EXPECT_NE(why.find("corner refiner"), std::string::npos) << why;
}

TEST(ZoneCalibOptions, OutOfRangeOptionsFailRegistrationWithTheReason) {
  ZoneCalibOptions o;
  o.detector.max_hamming = 3;
  std::string why;
  EXPECT_FALSE(CalibrateZone(geometry::CameraModel{}, field::FieldLayout{}, cv::Mat(), o, &why));
  EXPECT_NE(why.find("--max-hamming: expected 0..2"), std::string::npos) << why;
}

TEST(ListImages, ImageFilesOfAnyCaseSortedOthersSkipped) {
  const fs::path dir = fs::path(testing::TempDir()) / "calib_commands_list";
  fs::remove_all(dir);
  fs::create_directories(dir);
  for (const char* name : {"b.PNG", "a.jpg", "c.tiff", "notes.txt", "d.pgm"}) std::ofstream(dir / name) << "x";
  fs::create_directories(dir / "sub.png");  // a folder, whatever its name
  const auto files = ListImages(dir.string());
  std::vector<std::string> names;
  for (const auto& f : files) names.push_back(fs::path(f).filename().string());
  EXPECT_EQ(names, (std::vector<std::string>{"a.jpg", "b.PNG", "c.tiff", "d.pgm"}));
}

TEST(ListImages, MissingOrEmptyFolderIsNamed) {
  const fs::path empty = fs::path(testing::TempDir()) / "calib_commands_empty";
  fs::remove_all(empty);
  fs::create_directories(empty);
  std::ofstream(empty / "readme.txt") << "no images";
  try {
    ListImages(empty.string());
    FAIL() << "no exception";
  } catch (const util::ConfigError& e) {
    EXPECT_EQ(e.file(), empty.string());
    EXPECT_NE(std::string(e.what()).find("no images in the folder"), std::string::npos) << e.what();
  }
  try {
    ListImages("/nonexistent/views");
    FAIL() << "no exception";
  } catch (const util::ConfigError& e) {
    EXPECT_EQ(std::string(e.what()), "/nonexistent/views: images folder not found");
  }
}

TEST(IntrinsicsReport, DroppedViewsPerViewErrorsCameraAndCoverage) {
  IntrinsicsResult r;
  r.camera.model = geometry::LensModel::kPinhole;
  r.camera.width = 1280;
  r.camera.height = 720;
  r.camera.fx = 915.3851;
  r.camera.fy = 913.9884;
  r.camera.cx = 643.2069;
  r.camera.cy = 356.7421;
  r.camera.distortion = {-0.110769, 0.0307547, 0.000393428, -0.000338026, -0.0054418};
  r.rms_px = 0.04883;
  r.view_rms_px = {{"board_000.png", 0.0653}, {"board_001.png", 0.03204}};
  r.rejected = {{"board_002.png", "reprojection RMS 4.00 px is an outlier (median 0.05 px)"}};
  r.uncovered_cells = 2;
  r.uncovered = "row 1 col 1, row 4 col 4";
  EXPECT_EQ(IntrinsicsReport(r),
            "dropped board_002.png: reprojection RMS 4.00 px is an outlier (median 0.05 px)\n"
            "per-view RMS (px):\n"
            "  board_000.png                0.0653\n"
            "  board_001.png                0.0320\n"
            "pinhole model, 1280x720, 2 views, RMS 0.0488 px\n"
            "fx 915.385 fy 913.988 cx 643.207 cy 356.742 distortion -0.110769 0.0307547 0.000393428 -0.000338026 -0.0054418\n"
            "warning: the views leave 2 of 16 image cells without corners (row 1 col 1, row 4 col 4); add views there\n");
  r.uncovered_cells = 0;
  r.rejected.clear();
  EXPECT_EQ(IntrinsicsReport(r).find("warning"), std::string::npos);
  EXPECT_EQ(IntrinsicsReport(r).find("dropped"), std::string::npos);
}

TEST(ZoneReport, PerTagResidualsIgnoredTagsAndTheCameraPosition) {
  ZoneCalibResult r;
  r.registration.tags = {{0, 0.0294, 0.076, true}, {8, 1.5, 4.2, false}};
  r.ignored = {40, 41};
  r.zone.polygon_from_camera.translation() = Eigen::Vector3d(1.8186, 1.192, 2.1997);
  r.zone.tags_used = {0};
  r.zone.residual_px = 0.0294;
  r.zone.residual_mm = 0.076;
  r.zone.calibration_id = "22eafe43064f52a8";
  EXPECT_EQ(ZoneReport(r),
            "tag        rms_px     rms_mm  used\n"
            "0          0.0294      0.076  yes\n"
            "8          1.5000      4.200  no (outlier)\n"
            "ignored 2 tags that are not floor or landmark tags: 40 41\n"
            "camera at (1.8186, 1.1920, 2.1997) m in the polygon; 1 tags used, RMS 0.0294 px, 0.076 mm; calibration "
            "22eafe43064f52a8\n"
            "note: fewer than 4 floor tags: no floor homography for --mapping homography\n"
            "surveyed tags never seen: none\n");
  r.zone.polygon_from_image = Eigen::Matrix3d::Identity();
  EXPECT_EQ(ZoneReport(r).find("note:"), std::string::npos);
}

TEST(ZoneReport, PooledFramesAndTheSurveyedTagsNeverSeen) {
  ZoneCalibResult r;
  r.registration.tags = {{0, 0.03, 0.07, true}, {5, 0.04, 0.08, true}};
  r.frames = 30;
  r.frames_seen = {{0, 30}, {5, 15}};
  r.unseen.in_view = {7};
  r.unseen.out_of_view = {1, 2};
  const std::string report = ZoneReport(r);
  EXPECT_NE(report.find("pooled 30 frames; tags seen on only some: 5 (15/30)\n"), std::string::npos) << report;
  EXPECT_NE(report.find("surveyed tags never seen: 1 in the view (hidden or undetectable): 7; 2 outside the view: 1 2\n"),
            std::string::npos)
      << report;
  r.frames_seen[5] = 30;
  r.unseen.in_view.clear();
  EXPECT_NE(ZoneReport(r).find("pooled 30 frames; every tag seen on all of them\n"), std::string::npos) << ZoneReport(r);
  EXPECT_NE(ZoneReport(r).find("0 in the view (hidden or undetectable): none;"), std::string::npos) << ZoneReport(r);
}

}  // namespace
}  // namespace birdseye::calib
