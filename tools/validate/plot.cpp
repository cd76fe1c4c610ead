#include "validate/plot.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "mfcalib/core/atomic_file.hpp"
#include "mfcalib/core/error.hpp"

namespace mfcalib::validate {

namespace {

cv::Scalar bgr(const Rgb& c) { return cv::Scalar(c.b, c.g, c.r); }

// "Nice" tick step (1, 2, 5 x 10^k) giving about `target` ticks over the span.
double niceStep(double span, int target) {
  const double raw = span / std::max(1, target);
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  const double f = raw / mag;
  return (f < 1.5 ? 1.0 : f < 3.5 ? 2.0 : f < 7.5 ? 5.0 : 10.0) * mag;
}

std::string formatTick(double v) {
  char buf[32];
  if (std::abs(v) < 1e-12) v = 0;
  std::snprintf(buf, sizeof(buf), "%g", v);
  return buf;
}

void putCentered(cv::Mat& img, const std::string& text, cv::Point center, double scale, int thickness = 1) {
  int base = 0;
  const cv::Size s = cv::getTextSize(text, cv::FONT_HERSHEY_SIMPLEX, scale, thickness, &base);
  cv::putText(img, text, cv::Point(center.x - s.width / 2, center.y + s.height / 2), cv::FONT_HERSHEY_SIMPLEX,
              scale, cv::Scalar(20, 20, 20), thickness, cv::LINE_AA);
}

void savePng(const std::filesystem::path& file, const cv::Mat& img) {
  writeFileAtomic(file, [&](const std::filesystem::path& tmp) {
    std::vector<unsigned char> bytes;
    if (!cv::imencode(".png", img, bytes)) throw Error(file, "cannot encode PNG");
    FILE* f = std::fopen(tmp.c_str(), "wb");
    if (!f) throw Error(file, "cannot open for writing");
    const size_t n = std::fwrite(bytes.data(), 1, bytes.size(), f);
    const bool ok = std::fclose(f) == 0 && n == bytes.size();
    if (!ok) throw Error(file, "write failed");
  });
}

struct Axes {
  cv::Rect area;
  double x0, x1, y0, y1;
  bool log_x;
  double tx(double x) const { return log_x ? std::log10(x) : x; }
  cv::Point map(double x, double y) const {
    const double u = (tx(x) - tx(x0)) / (tx(x1) - tx(x0));
    const double v = (y - y0) / (y1 - y0);
    return {area.x + static_cast<int>(std::lround(u * area.width)),
            area.y + area.height - static_cast<int>(std::lround(v * area.height))};
  }
};

void drawAxes(cv::Mat& img, const Axes& ax, const PlotOptions& o) {
  cv::rectangle(img, ax.area, cv::Scalar(60, 60, 60), 1);
  // y ticks and grid
  const double ys = niceStep(ax.y1 - ax.y0, 6);
  for (double y = std::ceil(ax.y0 / ys) * ys; y <= ax.y1 + 1e-9 * ys; y += ys) {
    const cv::Point p = ax.map(ax.x0, y);
    cv::line(img, p, cv::Point(ax.area.x + ax.area.width, p.y), cv::Scalar(225, 225, 225), 1);
    int base = 0;
    const std::string t = formatTick(y);
    const cv::Size s = cv::getTextSize(t, cv::FONT_HERSHEY_SIMPLEX, 0.4, 1, &base);
    cv::putText(img, t, cv::Point(p.x - s.width - 6, p.y + 4), cv::FONT_HERSHEY_SIMPLEX, 0.4, cv::Scalar(40, 40, 40), 1,
                cv::LINE_AA);
  }
  // x ticks
  if (ax.log_x) {
    for (double d = std::floor(std::log10(ax.x0)); d <= std::ceil(std::log10(ax.x1)); d += 1)
      for (double m : {1.0, 2.0, 5.0}) {
        const double x = m * std::pow(10.0, d);
        if (x < ax.x0 * 0.999 || x > ax.x1 * 1.001) continue;
        const cv::Point p = ax.map(x, ax.y0);
        cv::line(img, cv::Point(p.x, ax.area.y), p, cv::Scalar(225, 225, 225), 1);
        putCentered(img, formatTick(x), cv::Point(p.x, p.y + 14), 0.4);
      }
  } else {
    const double xs = niceStep(ax.x1 - ax.x0, 8);
    for (double x = std::ceil(ax.x0 / xs) * xs; x <= ax.x1 + 1e-9 * xs; x += xs) {
      const cv::Point p = ax.map(x, ax.y0);
      cv::line(img, cv::Point(p.x, ax.area.y), p, cv::Scalar(225, 225, 225), 1);
      putCentered(img, formatTick(x), cv::Point(p.x, p.y + 14), 0.4);
    }
  }
  putCentered(img, o.title, cv::Point(img.cols / 2, 18), 0.6, 1);
  putCentered(img, o.x_label, cv::Point(ax.area.x + ax.area.width / 2, img.rows - 14), 0.5);
  // Vertical y label: draw horizontally into a strip and rotate.
  if (!o.y_label.empty()) {
    cv::Mat strip(24, ax.area.height, CV_8UC3, cv::Scalar(255, 255, 255));
    putCentered(strip, o.y_label, cv::Point(strip.cols / 2, 12), 0.5);
    cv::Mat rot;
    cv::rotate(strip, rot, cv::ROTATE_90_COUNTERCLOCKWISE);
    rot.copyTo(img(cv::Rect(4, ax.area.y, rot.cols, rot.rows)));
  }
}

}  // namespace

Rgb paletteColor(int i) {
  static const Rgb p[] = {{31, 119, 180}, {255, 127, 14}, {44, 160, 44},  {214, 39, 40},  {148, 103, 189},
                          {140, 86, 75},  {227, 119, 194}, {127, 127, 127}, {188, 189, 34}, {23, 190, 207}};
  return p[((i % 10) + 10) % 10];
}

void PlotOptions::check() const {
  if (width < 200 || height < 150) throw Error("plot: size must be at least 200x150 pixels");
}

void writeLinePlot(const std::filesystem::path& file, const std::vector<PlotSeries>& series, const PlotOptions& o) {
  o.check();
  double x0 = INFINITY, x1 = -INFINITY, y0 = INFINITY, y1 = -INFINITY;
  for (const auto& s : series) {
    if (s.x.size() != s.y.size()) throw Error(file, "plot series '" + s.name + "' has x and y of different sizes");
    for (size_t i = 0; i < s.x.size(); ++i) {
      if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i]) || (o.log_x && s.x[i] <= 0)) continue;
      x0 = std::min(x0, s.x[i]);
      x1 = std::max(x1, s.x[i]);
      y0 = std::min(y0, s.y[i]);
      y1 = std::max(y1, s.y[i]);
    }
  }
  if (!(x0 <= x1)) throw Error(file, "plot has no finite data");
  if (std::isfinite(o.x_min)) x0 = o.x_min;
  if (std::isfinite(o.x_max)) x1 = o.x_max;
  if (std::isfinite(o.y_min)) y0 = o.y_min;
  if (std::isfinite(o.y_max)) y1 = o.y_max;
  if (x1 - x0 <= 0) { x0 -= 0.5; x1 += 0.5; }
  if (y1 - y0 <= 0) { y0 -= 0.5; y1 += 0.5; }
  if (!std::isfinite(o.y_max)) y1 += 0.05 * (y1 - y0);
  if (!std::isfinite(o.y_min)) y0 -= 0.05 * (y1 - y0);

  cv::Mat img(o.height, o.width, CV_8UC3, cv::Scalar(255, 255, 255));
  const Axes ax{cv::Rect(70, 34, o.width - 70 - 170, o.height - 34 - 44), x0, x1, y0, y1, o.log_x};
  drawAxes(img, ax, o);
  for (size_t k = 0; k < series.size(); ++k) {
    const auto& s = series[k];
    std::vector<cv::Point> pts;
    for (size_t i = 0; i < s.x.size(); ++i)
      if (std::isfinite(s.x[i]) && std::isfinite(s.y[i]) && !(o.log_x && s.x[i] <= 0)) pts.push_back(ax.map(s.x[i], s.y[i]));
    if (s.line && pts.size() > 1) cv::polylines(img, pts, false, bgr(s.color), 2, cv::LINE_AA);
    if (s.markers)
      for (const auto& p : pts) cv::circle(img, p, 3, bgr(s.color), cv::FILLED, cv::LINE_AA);
    // legend
    const int ly = ax.area.y + 12 + static_cast<int>(k) * 18;
    const int lx = ax.area.x + ax.area.width + 12;
    cv::line(img, cv::Point(lx, ly), cv::Point(lx + 20, ly), bgr(s.color), 2, cv::LINE_AA);
    cv::putText(img, s.name, cv::Point(lx + 26, ly + 4), cv::FONT_HERSHEY_SIMPLEX, 0.42, cv::Scalar(20, 20, 20), 1,
                cv::LINE_AA);
  }
  savePng(file, img);
}

void writeStripPlots(const std::filesystem::path& file, const std::vector<std::string>& categories,
                     const std::vector<StripPanel>& panels, const std::string& title, int panel_width, int height) {
  if (panels.empty() || categories.empty()) throw Error(file, "strip plot needs at least one panel and category");
  cv::Mat img(height, panel_width * static_cast<int>(panels.size()) + 20, CV_8UC3, cv::Scalar(255, 255, 255));
  putCentered(img, title, cv::Point(img.cols / 2, 16), 0.6);
  for (size_t p = 0; p < panels.size(); ++p) {
    const auto& panel = panels[p];
    double lo = INFINITY, hi = -INFINITY;
    for (const auto& v : panel.values)
      for (double x : v)
        if (std::isfinite(x)) { lo = std::min(lo, x); hi = std::max(hi, x); }
    if (!(lo <= hi)) { lo = -1; hi = 1; }
    const double m = std::max(std::abs(lo), std::abs(hi));  // symmetric about 0: errors around the truth
    lo = -1.1 * std::max(m, 1e-9);
    hi = -lo;
    const int x_off = 20 + static_cast<int>(p) * panel_width;
    const Axes ax{cv::Rect(x_off + 50, 50, panel_width - 62, height - 50 - 70), -0.5,
                  static_cast<double>(categories.size()) - 0.5, lo, hi, false};
    cv::rectangle(img, ax.area, cv::Scalar(60, 60, 60), 1);
    const double ys = niceStep(hi - lo, 6);
    for (double y = std::ceil(lo / ys) * ys; y <= hi; y += ys) {
      const cv::Point q = ax.map(-0.5, y);
      cv::line(img, q, cv::Point(ax.area.x + ax.area.width, q.y), cv::Scalar(225, 225, 225), 1);
      cv::putText(img, formatTick(y), cv::Point(x_off + 2, q.y + 4), cv::FONT_HERSHEY_SIMPLEX, 0.35,
                  cv::Scalar(40, 40, 40), 1, cv::LINE_AA);
    }
    cv::line(img, ax.map(-0.5, 0), ax.map(categories.size() - 0.5, 0), cv::Scalar(90, 90, 90), 1);
    putCentered(img, panel.title, cv::Point(ax.area.x + ax.area.width / 2, 38), 0.5);
    for (size_t c = 0; c < categories.size(); ++c) {
      const cv::Point base = ax.map(static_cast<double>(c), lo);
      cv::Mat strip(16, 60, CV_8UC3, cv::Scalar(255, 255, 255));
      putCentered(strip, categories[c].substr(0, 9), cv::Point(30, 8), 0.35);
      cv::Mat rot;
      cv::rotate(strip, rot, cv::ROTATE_90_COUNTERCLOCKWISE);
      const int rx = std::clamp(base.x - 8, 0, img.cols - rot.cols), ry = std::min(base.y + 4, img.rows - rot.rows);
      rot.copyTo(img(cv::Rect(rx, ry, rot.cols, rot.rows)));
      if (c >= panel.values.size()) continue;
      const auto& v = panel.values[c];
      for (size_t i = 0; i < v.size(); ++i) {
        if (!std::isfinite(v[i])) continue;
        // Deterministic horizontal jitter so overlapping samples stay visible.
        const double jitter = (static_cast<double>((i * 37) % 11) / 10.0 - 0.5) * 0.5;
        cv::circle(img, ax.map(static_cast<double>(c) + jitter, v[i]), 3, bgr(paletteColor(static_cast<int>(c))),
                   cv::FILLED, cv::LINE_AA);
      }
    }
  }
  savePng(file, img);
}

}  // namespace mfcalib::validate
