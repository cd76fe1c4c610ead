#pragma once
// Small raster plots (PNG) for the validation reports: line/scatter plots and per-category strip
// plots (the paper's Fig. 8). Drawn with OpenCV's primitives and Hershey fonts, so no plotting
// stack is needed on the machine.
#include <filesystem>
#include <limits>
#include <string>
#include <vector>

namespace mfcalib::validate {

struct Rgb {
  unsigned char r = 0, g = 0, b = 0;
};
/// A distinguishable colour for series i (tab10-like palette).
Rgb paletteColor(int i);

struct PlotSeries {
  std::string name;
  std::vector<double> x, y;
  bool line = true;       ///< connect points (sorted as given)
  bool markers = true;
  Rgb color = paletteColor(0);
};

struct PlotOptions {
  std::string title, x_label, y_label;
  int width = 900, height = 600;  ///< pixels
  bool log_x = false;
  /// Axis ranges; NaN = from the data.
  double x_min = std::numeric_limits<double>::quiet_NaN(), x_max = std::numeric_limits<double>::quiet_NaN();
  double y_min = std::numeric_limits<double>::quiet_NaN(), y_max = std::numeric_limits<double>::quiet_NaN();
  void check() const;
};

/// Writes a PNG (atomically). Throws mfcalib::Error on empty data or bad options.
void writeLinePlot(const std::filesystem::path& file, const std::vector<PlotSeries>& series,
                   const PlotOptions& options);

/// One panel per entry of `panels` (e.g. rx ry rz tx ty tz), each a strip plot of values per
/// category (e.g. per scene), side by side. values[panel][category] = samples.
struct StripPanel {
  std::string title;  ///< e.g. "rx [deg]"
  std::vector<std::vector<double>> values;
};
void writeStripPlots(const std::filesystem::path& file, const std::vector<std::string>& categories,
                     const std::vector<StripPanel>& panels, const std::string& title, int panel_width = 260,
                     int height = 420);

}  // namespace mfcalib::validate
