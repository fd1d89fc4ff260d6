#pragma once
// PNG figures for the reports, drawn with OpenCV: a plot area with nice axis ticks and labels,
// lines, points, arrows, bars, text and a legend. Data coordinates; y up.
#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace birdseye::report {

// Colours (BGR) used across reports, picked apart for colour-blind readers (Okabe-Ito).
inline const cv::Scalar kBlue{178, 114, 0}, kOrange{0, 159, 230}, kGreen{115, 158, 0}, kRed{0, 94, 213},
    kPurple{167, 121, 204}, kSky{233, 180, 86}, kGrey{140, 140, 140}, kBlack{0, 0, 0};
const cv::Scalar& SeriesColour(size_t i);

class Figure {
 public:
  Figure(int width, int height, const std::string& title, const std::string& x_label, const std::string& y_label);
  // Data range shown; equal_aspect keeps metres square (maps).
  void SetRange(double x0, double x1, double y0, double y1, bool equal_aspect = false);
  // Range around the points with a margin fraction.
  void FitRange(const std::vector<cv::Point2d>& points, double margin = 0.05, bool equal_aspect = false);
  void Line(const std::vector<cv::Point2d>& points, const cv::Scalar& colour, int thickness = 2);
  void Points(const std::vector<cv::Point2d>& points, const cv::Scalar& colour, int radius = 3);
  void Arrow(cv::Point2d from, cv::Point2d to, const cv::Scalar& colour, int thickness = 2);
  void Rect(cv::Point2d lo, cv::Point2d hi, const cv::Scalar& colour, bool filled, int thickness = 1);
  void Polygon(const std::vector<cv::Point2d>& points, const cv::Scalar& colour, bool filled, int thickness = 1);
  void Text(cv::Point2d at, const std::string& text, const cv::Scalar& colour, double scale = 0.45);
  // Vertical bars at x with the given width (data units), from 0 to y.
  void Bar(double x, double width, double y, const cv::Scalar& colour);
  void Legend(const std::vector<std::pair<std::string, cv::Scalar>>& entries);
  // Draws axes and writes the PNG; false with *why when it cannot be written.
  bool Save(const std::string& path, std::string* why);
  cv::Point ToPixel(cv::Point2d p) const;
  const cv::Mat& image() const { return image_; }

 private:
  void DrawAxes();
  cv::Mat image_;
  cv::Rect area_;
  double x0_ = 0, x1_ = 1, y0_ = 0, y1_ = 1;
  std::string title_, x_label_, y_label_;
  std::vector<std::pair<std::string, cv::Scalar>> legend_;
};

// Counts of values in equal bins over [lo, hi].
struct Histogram {
  double lo = 0, hi = 1;    // the binned range, the values' units
  std::vector<int> counts;  // per bin, from lo up
  double BinWidth() const { return counts.empty() ? 0 : (hi - lo) / counts.size(); }
};
// bins (at least 1) over [lo, hi]: a value below lo counts in the first bin, one at or above hi
// in the last; NaN values are not counted.
Histogram MakeHistogram(const std::vector<double>& values, int bins, double lo, double hi);
// The range from the values: [min(0, smallest), largest] ([0, 1] when empty; one unit wide
// when every value is the same), so every value is counted and the largest is in the last bin.
Histogram MakeHistogram(const std::vector<double>& values, int bins);

// A histogram of values (MakeHistogram(values, bins)) as a figure.
bool SaveHistogram(const std::vector<double>& values, int bins, const std::string& title, const std::string& x_label,
                   const std::string& path, std::string* why);

}  // namespace birdseye::report
