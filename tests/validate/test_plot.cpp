// The report plots: files decode, have the requested size, and draw the data in the series colour.
#include <gtest/gtest.h>

#include <filesystem>

#include "mfcalib/core/error.hpp"
#include "mfcalib/core/image_io.hpp"
#include "validate/plot.hpp"

using namespace mfcalib;
using namespace mfcalib::validate;

namespace {
int countColour(const Image8& img, const Rgb& c) {
  int n = 0;
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x)
      if (img.at(x, y, 0) == c.r && img.at(x, y, 1) == c.g && img.at(x, y, 2) == c.b) ++n;
  return n;
}
}  // namespace

TEST(Plot, LinePlotDrawsSeries) {
  const auto dir = std::filesystem::temp_directory_path() / "mfcalib_test_plot";
  std::filesystem::create_directories(dir);
  PlotSeries s;
  s.name = "rotation";
  s.x = {1, 2, 5, 10, 15};
  s.y = {0.01, 0.02, 0.05, 0.2, 1.0};
  s.color = paletteColor(3);
  PlotOptions o;
  o.title = "basin";
  o.x_label = "initial error [deg]";
  o.y_label = "final error [deg]";
  writeLinePlot(dir / "line.png", {s}, o);
  const Image8 img = readImage8(dir / "line.png");
  EXPECT_EQ(img.width, o.width);
  EXPECT_EQ(img.height, o.height);
  EXPECT_GT(countColour(img, s.color), 200);  // the polyline and markers
  o.log_x = true;
  writeLinePlot(dir / "log.png", {s}, o);
  EXPECT_TRUE(std::filesystem::exists(dir / "log.png"));
  // No partial files left behind.
  for (const auto& e : std::filesystem::directory_iterator(dir))
    EXPECT_EQ(e.path().filename().string().rfind(".tmp-", 0), std::string::npos);
}

TEST(Plot, StripPlotAndErrors) {
  const auto dir = std::filesystem::temp_directory_path() / "mfcalib_test_plot";
  std::filesystem::create_directories(dir);
  StripPanel p{"rx [deg]", {{0.01, -0.02, 0.03}, {0.05}}};
  writeStripPlots(dir / "strip.png", {"office", "street"}, {p, p}, "converged extrinsics");
  const Image8 img = readImage8(dir / "strip.png");
  EXPECT_GT(countColour(img, paletteColor(0)), 20);
  EXPECT_GT(countColour(img, paletteColor(1)), 5);
  EXPECT_THROW(writeLinePlot(dir / "empty.png", {}, PlotOptions{}), Error);
  PlotSeries bad;
  bad.x = {1, 2};
  bad.y = {1};
  EXPECT_THROW(writeLinePlot(dir / "bad.png", {bad}, PlotOptions{}), Error);
  EXPECT_FALSE(std::filesystem::exists(dir / "bad.png"));
}
