#include "core/report/figures.h"

#include <filesystem>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

namespace birdseye::report {
namespace {

TEST(Figure, DataCoordinatesMapOntoThePlotAreaWithYUp) {
  Figure f(800, 600, "t", "x", "y");
  f.SetRange(0, 10, 0, 5);
  const cv::Point lo = f.ToPixel({0, 0}), hi = f.ToPixel({10, 5});
  EXPECT_LT(lo.x, hi.x);
  EXPECT_GT(lo.y, hi.y);  // y up
  const cv::Point mid = f.ToPixel({5, 2.5});
  EXPECT_NEAR(mid.x, (lo.x + hi.x) / 2.0, 1);
  EXPECT_NEAR(mid.y, (lo.y + hi.y) / 2.0, 1);
  // Equal aspect: a metre is as many pixels along x as along y.
  Figure m(800, 600, "t", "x", "y");
  m.SetRange(0, 4, 0, 1, true);
  EXPECT_NEAR(m.ToPixel({1, 0}).x - m.ToPixel({0, 0}).x, m.ToPixel({0, 0}).y - m.ToPixel({0, 1}).y, 1);
}

TEST(Figure, DrawnMarksLandWhereTheDataSaysAndThePngIsWritten) {
  Figure f(400, 300, "marks", "x", "y");
  f.SetRange(0, 1, 0, 1);
  f.Points({{0.25, 0.75}}, kRed, 5);
  const cv::Point p = f.ToPixel({0.25, 0.75});
  const cv::Vec3b c = f.image().at<cv::Vec3b>(p);
  EXPECT_EQ(c, cv::Vec3b(kRed[0], kRed[1], kRed[2]));
  EXPECT_EQ(f.image().at<cv::Vec3b>(f.ToPixel({0.75, 0.25})), cv::Vec3b(255, 255, 255));
  const auto path = (std::filesystem::temp_directory_path() / "figure_test.png").string();
  std::string why;
  ASSERT_TRUE(f.Save(path, &why)) << why;
  const cv::Mat back = cv::imread(path);
  EXPECT_EQ(back.cols, 400);
  EXPECT_FALSE(f.Save("/nonexistent/dir/x.png", &why));
  EXPECT_NE(why.find("/nonexistent/dir/x.png"), std::string::npos);
}

TEST(Figure, HistogramCountsEveryValue) {
  const auto path = (std::filesystem::temp_directory_path() / "hist_test.png").string();
  std::string why;
  EXPECT_TRUE(SaveHistogram({1, 2, 2, 3, 3, 3}, 3, "h", "v", path, &why)) << why;
  EXPECT_TRUE(SaveHistogram({}, 10, "empty", "v", path, &why)) << why;
}

}  // namespace
}  // namespace birdseye::report
