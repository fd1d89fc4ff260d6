#include "core/report/figures.h"

#include <cmath>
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
  // Range [0, 3] from the values, bins [0, 1), [1, 2), [2, 3]: the largest value is in the last.
  Histogram h = MakeHistogram({1, 2, 2, 3, 3, 3}, 3);
  EXPECT_EQ(h.lo, 0);
  EXPECT_EQ(h.hi, 3);
  EXPECT_EQ(h.counts, (std::vector<int>{0, 1, 5}));
  // A negative value widens the range below 0: [-2, 4] in 3 bins of 2.
  h = MakeHistogram({-2, -0.5, 0, 1.5, 2, 4}, 3);
  EXPECT_EQ(h.lo, -2);
  EXPECT_EQ(h.counts, (std::vector<int>{2, 2, 2}));
  // A stated range: values outside it land in the edge bins, NaN is not counted.
  h = MakeHistogram({-1, 0, 1.99, 2, 9.99, 10, 42, std::nan("")}, 5, 0, 10);
  EXPECT_EQ(h.counts, (std::vector<int>{3, 1, 0, 0, 3}));
  EXPECT_EQ(MakeHistogram({}, 10).counts, std::vector<int>(10, 0));
  EXPECT_EQ(MakeHistogram({5, 5}, 2).counts, (std::vector<int>{0, 2})) << "[0, 5]: 5 is the largest, in the last bin";
  h = MakeHistogram({-3, -3}, 2);
  EXPECT_EQ(h.hi, -2) << "one value below 0: a range one unit wide";
  EXPECT_EQ(h.counts, (std::vector<int>{2, 0}));
  const auto path = (std::filesystem::temp_directory_path() / "hist_test.png").string();
  std::string why;
  ASSERT_TRUE(SaveHistogram({1, 2, 2, 3, 3, 3}, 3, "h", "v", path, &why)) << why;
  EXPECT_EQ(cv::imread(path).cols, 800);
}

}  // namespace
}  // namespace birdseye::report
