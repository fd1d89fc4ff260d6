#include "core/geometry/camera_io.h"

#include <fstream>

#include <gtest/gtest.h>

#include "core/util/config_error.h"

namespace birdseye::geometry {
namespace {

CameraModel Sample(LensModel model) {
  CameraModel c;
  c.model = model;
  c.width = 1920;
  c.height = 1080;
  c.fx = 1400.25;
  c.fy = 1399.75;
  c.cx = 955.5;
  c.cy = 541.125;
  c.distortion = model == LensModel::kFisheye ? std::vector<double>{0.1, -0.02, 0.003, -0.0004}
                                              : std::vector<double>{-0.2, 0.05, 0.001, -0.002, 0.01};
  return c;
}

void ExpectSame(const CameraModel& a, const CameraModel& b) {
  EXPECT_EQ(a.model, b.model);
  EXPECT_EQ(a.width, b.width);
  EXPECT_EQ(a.height, b.height);
  EXPECT_DOUBLE_EQ(a.fx, b.fx);
  EXPECT_DOUBLE_EQ(a.fy, b.fy);
  EXPECT_DOUBLE_EQ(a.cx, b.cx);
  EXPECT_DOUBLE_EQ(a.cy, b.cy);
  ASSERT_EQ(a.distortion.size(), b.distortion.size());
  for (size_t i = 0; i < a.distortion.size(); ++i) EXPECT_DOUBLE_EQ(a.distortion[i], b.distortion[i]);
  EXPECT_DOUBLE_EQ(a.readout_time_s, b.readout_time_s);
}

class CameraFileRoundTrip
    : public testing::TestWithParam<std::tuple<LensModel, CameraFileFormat>> {};

TEST_P(CameraFileRoundTrip, WritesAndReadsTheSameModel) {
  const auto [model, format] = GetParam();
  const std::string path = testing::TempDir() + "cam_" + std::to_string(int(model)) +
                           std::to_string(int(format)) + ".yaml";
  CameraModel c = Sample(model);
  SaveCamera(path, c, format);
  ExpectSame(LoadCamera(path), c);
  c.readout_time_s = 0.0251;  // a rolling shutter's readout, s
  SaveCamera(path, c, format);
  ExpectSame(LoadCamera(path), c);
}

INSTANTIATE_TEST_SUITE_P(
    AllFormats, CameraFileRoundTrip,
    testing::Combine(testing::Values(LensModel::kPinhole, LensModel::kFisheye),
                     testing::Values(CameraFileFormat::kOpenCv, CameraFileFormat::kRos)));

std::string Write(const std::string& name, const std::string& text) {
  const std::string path = testing::TempDir() + name;
  std::ofstream(path) << text;
  return path;
}

void ExpectError(const std::string& path, const std::string& needle) {
  try {
    LoadCamera(path);
    FAIL() << "no error for " << path;
  } catch (const util::ConfigError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(path), std::string::npos) << what;
    EXPECT_NE(what.find(needle), std::string::npos) << what;
  }
}

TEST(LoadCamera, ClearErrors) {
  ExpectError("/nonexistent/cam.yaml", "not found");
  ExpectError(Write("unknown_model.yaml",
                    "image_width: 640\nimage_height: 480\ncamera_matrix: {rows: 3, cols: 3, data: "
                    "[500, 0, 320, 0, 500, 240, 0, 0, 1]}\ndistortion_model: mei\n"),
              "unknown lens model 'mei'");
  ExpectError(Write("short_k.yaml",
                    "image_width: 640\nimage_height: 480\ncamera_matrix: {rows: 3, cols: 3, data: "
                    "[500, 0, 320]}\n"),
              "camera_matrix.data");
  ExpectError(Write("no_width.yaml", "image_height: 480\n"), "image_width");
  ExpectError(Write("bad_cv.yaml", "%YAML:1.0\n---\nimage_width: 640\nimage_height: 480\n"),
              "camera_matrix");
  ExpectError(Write("neg_focal.yaml",
                    "image_width: 640\nimage_height: 480\ncamera_matrix: {rows: 3, cols: 3, data: "
                    "[-5, 0, 320, 0, 500, 240, 0, 0, 1]}\n"),
              "focal");
  const std::string ros = "image_width: 640\nimage_height: 480\ncamera_matrix: {rows: 3, cols: 3, data: [500, 0, 320, 0, 500, 240, 0, 0, 1]}\n";
  ExpectError(Write("readout_neg.yaml", ros + "readout_time: -0.01\n"), "readout_time");
  ExpectError(Write("readout_big.yaml", ros + "readout_time: 3\n"), "readout_time");
  ExpectError(Write("readout_cv.yaml", "%YAML:1.0\n---\nimage_width: 640\nimage_height: 480\ncamera_matrix: !!opencv-matrix\n"
                                       "   rows: 3\n   cols: 3\n   dt: d\n   data: [ 500., 0., 320., 0., 500., 240., 0., 0., 1. ]\n"
                                       "readout_time: 2.5\n"),
              "readout_time");
}

TEST(LoadCamera, AnOpenCvFileWithoutDistortionLoadsAsDistortionFree) {
  // OpenCV's reshape threw on the empty distortion matrix (a cv::Exception, not a named error).
  const CameraModel c = LoadCamera(Write("no_dist_cv.yaml", "%YAML:1.0\n---\nimage_width: 640\nimage_height: 480\n"
                                                            "camera_matrix: !!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d\n"
                                                            "   data: [ 500., 0., 320., 0., 500., 240., 0., 0., 1. ]\n"));
  EXPECT_TRUE(c.distortion.empty());
  EXPECT_DOUBLE_EQ(c.fx, 500);
  EXPECT_DOUBLE_EQ(c.cy, 240);
}

// Found by tests/fuzz (fuzz_camera): OpenCV allocates the rows x cols an !!opencv-matrix header
// states before reading its data; these asked for 48 GB and 80 GB and ran out of memory.
TEST(LoadCamera, AMatrixHeaderAskingForGigabytesIsRefusedBeforeReading) {
  const std::string head = "%YAML:1.0\n---\nimage_width: 1280\nimage_height: 720\n";
  const std::string k = "   dt: d\n   data: [ 900., 0., 640., 0., 900., 360., 0., 0., 1. ]\n";
  ExpectError(Write("fuzz_cols.yaml", head + "camera_matrix: !!opencv-matrix\n   rows: 3\n   cols:CCCCCCCC 3\n" + k),
              "camera_matrix: expected an !!opencv-matrix with rows and cols 0..16");
  ExpectError(Write("huge_k.yaml", head + "camera_matrix: !!opencv-matrix\n   rows: 100000\n   cols: 100000\n" + k),
              "camera_matrix: expected an !!opencv-matrix");
  ExpectError(Write("huge_d.yaml", head + "camera_matrix: !!opencv-matrix\n   rows: 3\n   cols: 3\n" + k +
                                       "distortion_coefficients: !!opencv-matrix\n   rows: 1\n   cols: 2000000000\n   dt: d\n   data: [ 0. ]\n"),
              "distortion_coefficients: expected an !!opencv-matrix");
}

}  // namespace
}  // namespace birdseye::geometry
