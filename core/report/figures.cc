#include "core/report/figures.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

namespace birdseye::report {

const cv::Scalar& SeriesColour(size_t i) {
  static const cv::Scalar colours[] = {kBlue, kOrange, kGreen, kRed, kPurple, kSky, kGrey};
  return colours[i % 7];
}

namespace {
// A tick step of 1, 2 or 5 x 10^k giving about n ticks over span.
double NiceStep(double span, int n) {
  if (!(span > 0)) return 1;
  const double raw = span / n, p = std::pow(10.0, std::floor(std::log10(raw))), f = raw / p;
  return (f < 1.5 ? 1 : f < 3.5 ? 2 : f < 7.5 ? 5 : 10) * p;
}
std::string Number(double v, double step) {
  char s[32];
  const int decimals = std::max(0, static_cast<int>(-std::floor(std::log10(step) + 1e-9)));
  std::snprintf(s, sizeof(s), "%.*f", decimals, std::abs(v) < step * 1e-6 ? 0.0 : v);
  return s;
}
}  // namespace

Figure::Figure(int width, int height, const std::string& title, const std::string& x_label, const std::string& y_label)
    : image_(height, width, CV_8UC3, cv::Scalar(255, 255, 255)),
      area_(70, 40, width - 70 - 20, height - 40 - 50),
      title_(title),
      x_label_(x_label),
      y_label_(y_label) {}

void Figure::SetRange(double x0, double x1, double y0, double y1, bool equal_aspect) {
  if (!(x1 > x0)) x1 = x0 + 1;
  if (!(y1 > y0)) y1 = y0 + 1;
  if (equal_aspect) {
    const double sx = area_.width / (x1 - x0), sy = area_.height / (y1 - y0), s = std::min(sx, sy);
    const double cx = 0.5 * (x0 + x1), cy = 0.5 * (y0 + y1), hx = 0.5 * area_.width / s, hy = 0.5 * area_.height / s;
    x0 = cx - hx, x1 = cx + hx, y0 = cy - hy, y1 = cy + hy;
  }
  x0_ = x0, x1_ = x1, y0_ = y0, y1_ = y1;
}

void Figure::FitRange(const std::vector<cv::Point2d>& points, double margin, bool equal_aspect) {
  if (points.empty()) return SetRange(0, 1, 0, 1, equal_aspect);
  double a = points[0].x, b = a, c = points[0].y, d = c;
  for (const auto& p : points) a = std::min(a, p.x), b = std::max(b, p.x), c = std::min(c, p.y), d = std::max(d, p.y);
  const double mx = std::max(b - a, 1e-9) * margin, my = std::max(d - c, 1e-9) * margin;
  SetRange(a - mx, b + mx, c - my, d + my, equal_aspect);
}

cv::Point Figure::ToPixel(cv::Point2d p) const {
  const double u = area_.x + (p.x - x0_) / (x1_ - x0_) * area_.width;
  const double v = area_.y + area_.height - (p.y - y0_) / (y1_ - y0_) * area_.height;
  // Clamp far-off points so OpenCV's integer drawing stays sane.
  return {static_cast<int>(std::lround(std::clamp(u, -1e5, 1e5))), static_cast<int>(std::lround(std::clamp(v, -1e5, 1e5)))};
}

void Figure::Line(const std::vector<cv::Point2d>& points, const cv::Scalar& colour, int thickness) {
  std::vector<cv::Point> px;
  for (const auto& p : points) px.push_back(ToPixel(p));
  if (px.size() >= 2) cv::polylines(image_, px, false, colour, thickness, cv::LINE_AA);
}

void Figure::Points(const std::vector<cv::Point2d>& points, const cv::Scalar& colour, int radius) {
  for (const auto& p : points) cv::circle(image_, ToPixel(p), radius, colour, cv::FILLED, cv::LINE_AA);
}

void Figure::Arrow(cv::Point2d from, cv::Point2d to, const cv::Scalar& colour, int thickness) {
  const cv::Point a = ToPixel(from), b = ToPixel(to);
  const double len = std::hypot(b.x - a.x, b.y - a.y);
  cv::arrowedLine(image_, a, b, colour, thickness, cv::LINE_AA, 0, len > 0 ? std::min(0.3, 8.0 / len) : 0.1);
}

void Figure::Rect(cv::Point2d lo, cv::Point2d hi, const cv::Scalar& colour, bool filled, int thickness) {
  cv::rectangle(image_, ToPixel(lo), ToPixel(hi), colour, filled ? cv::FILLED : thickness, cv::LINE_AA);
}

void Figure::Polygon(const std::vector<cv::Point2d>& points, const cv::Scalar& colour, bool filled, int thickness) {
  std::vector<cv::Point> px;
  for (const auto& p : points) px.push_back(ToPixel(p));
  if (px.size() < 3) return;
  if (filled) {
    cv::fillPoly(image_, std::vector<std::vector<cv::Point>>{px}, colour, cv::LINE_AA);
  } else {
    cv::polylines(image_, px, true, colour, thickness, cv::LINE_AA);
  }
}

void Figure::Text(cv::Point2d at, const std::string& text, const cv::Scalar& colour, double scale) {
  cv::putText(image_, text, ToPixel(at), cv::FONT_HERSHEY_SIMPLEX, scale, colour, 1, cv::LINE_AA);
}

void Figure::Bar(double x, double width, double y, const cv::Scalar& colour) {
  Rect({x - width / 2, std::max(0.0, y0_)}, {x + width / 2, y}, colour, true);
}

void Figure::Legend(const std::vector<std::pair<std::string, cv::Scalar>>& entries) { legend_ = entries; }

void Figure::DrawAxes() {
  // Frame of the plot area; ticks and grid every nice step.
  const cv::Scalar grid(225, 225, 225);
  const double sx = NiceStep(x1_ - x0_, 8), sy = NiceStep(y1_ - y0_, 6);
  const auto font = cv::FONT_HERSHEY_SIMPLEX;
  for (double x = std::ceil(x0_ / sx) * sx; x <= x1_ + 1e-9 * sx; x += sx) {
    const int u = ToPixel({x, y0_}).x;
    cv::line(image_, {u, area_.y + area_.height}, {u, area_.y + area_.height + 5}, kBlack);
    const std::string s = Number(x, sx);
    const auto size = cv::getTextSize(s, font, 0.4, 1, nullptr);
    cv::putText(image_, s, {u - size.width / 2, area_.y + area_.height + 20}, font, 0.4, kBlack, 1, cv::LINE_AA);
  }
  for (double y = std::ceil(y0_ / sy) * sy; y <= y1_ + 1e-9 * sy; y += sy) {
    const int v = ToPixel({x0_, y}).y;
    cv::line(image_, {area_.x - 5, v}, {area_.x, v}, kBlack);
    const std::string s = Number(y, sy);
    const auto size = cv::getTextSize(s, font, 0.4, 1, nullptr);
    cv::putText(image_, s, {area_.x - 8 - size.width, v + 4}, font, 0.4, kBlack, 1, cv::LINE_AA);
  }
  cv::rectangle(image_, area_, kBlack, 1);
  cv::putText(image_, title_, {area_.x, 25}, font, 0.6, kBlack, 1, cv::LINE_AA);
  const auto xs = cv::getTextSize(x_label_, font, 0.45, 1, nullptr);
  cv::putText(image_, x_label_, {area_.x + area_.width / 2 - xs.width / 2, image_.rows - 10}, font, 0.45, kBlack, 1, cv::LINE_AA);
  // y label rotated: drawn on a strip and turned.
  const auto ys = cv::getTextSize(y_label_, font, 0.45, 1, nullptr);
  cv::Mat strip(ys.height + 8, ys.width + 4, CV_8UC3, cv::Scalar(255, 255, 255));
  cv::putText(strip, y_label_, {2, ys.height + 2}, font, 0.45, kBlack, 1, cv::LINE_AA);
  cv::Mat turned;
  cv::rotate(strip, turned, cv::ROTATE_90_COUNTERCLOCKWISE);
  const int top = std::max(0, area_.y + area_.height / 2 - turned.rows / 2);
  if (turned.rows + top <= image_.rows && turned.cols + 2 <= image_.cols) turned.copyTo(image_(cv::Rect(2, top, turned.cols, turned.rows)));
  int y = area_.y + 18;
  for (const auto& [name, colour] : legend_) {
    const auto size = cv::getTextSize(name, font, 0.45, 1, nullptr);
    const int x = area_.x + area_.width - size.width - 30;
    cv::rectangle(image_, {x - 4, y - 12}, {x + size.width + 26, y + 5}, cv::Scalar(255, 255, 255), cv::FILLED);
    cv::rectangle(image_, {x, y - 8}, {x + 14, y + 2}, colour, cv::FILLED);
    cv::putText(image_, name, {x + 20, y + 2}, font, 0.45, kBlack, 1, cv::LINE_AA);
    y += 20;
  }
}

bool Figure::Save(const std::string& path, std::string* why) {
  // Whatever was drawn outside the plot area is cleared before the axes go on.
  const cv::Scalar white(255, 255, 255);
  cv::rectangle(image_, {0, 0}, {image_.cols, area_.y - 1}, white, cv::FILLED);
  cv::rectangle(image_, {0, area_.y + area_.height + 1}, {image_.cols, image_.rows}, white, cv::FILLED);
  cv::rectangle(image_, {0, 0}, {area_.x - 1, image_.rows}, white, cv::FILLED);
  cv::rectangle(image_, {area_.x + area_.width + 1, 0}, {image_.cols, image_.rows}, white, cv::FILLED);
  DrawAxes();
  bool ok = false;
  try {
    ok = cv::imwrite(path, image_);
  } catch (const cv::Exception&) {
    ok = false;
  }
  if (!ok && why) *why = path + ": cannot write the PNG";
  return ok;
}

Histogram MakeHistogram(const std::vector<double>& values, int bins, double lo, double hi) {
  Histogram h;
  h.lo = lo;
  h.hi = hi;
  h.counts.assign(std::max(1, bins), 0);
  const double w = h.BinWidth();
  const int last = static_cast<int>(h.counts.size()) - 1;
  for (double v : values) {
    if (std::isnan(v)) continue;
    const double k = w > 0 ? std::floor((v - lo) / w) : 0;
    h.counts[static_cast<size_t>(std::clamp<double>(k, 0, last))]++;
  }
  return h;
}

Histogram MakeHistogram(const std::vector<double>& values, int bins) {
  double lo = 0, hi = 1;
  if (!values.empty()) {
    lo = std::min(0.0, *std::min_element(values.begin(), values.end()));
    hi = *std::max_element(values.begin(), values.end());
    if (!(hi > lo)) hi = lo + 1;
  }
  return MakeHistogram(values, bins, lo, hi);
}

bool SaveHistogram(const std::vector<double>& values, int bins, const std::string& title, const std::string& x_label,
                   const std::string& path, std::string* why) {
  Figure f(800, 450, title, x_label, "count");
  const Histogram h = MakeHistogram(values, bins);
  const double w = h.BinWidth();
  f.SetRange(h.lo, h.hi, 0, *std::max_element(h.counts.begin(), h.counts.end()) * 1.1 + 1);
  for (size_t i = 0; i < h.counts.size(); ++i) f.Bar(h.lo + (i + 0.5) * w, w * 0.92, h.counts[i], kBlue);
  return f.Save(path, why);
}

}  // namespace birdseye::report
