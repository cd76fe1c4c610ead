// The shared real captures (a 64-ring automotive LiDAR): binary_compressed and ascii PCD.
// Expected numbers were obtained independently (a separate LZF decoder / a line count).
// Skipped when the shared data folder is absent.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>

#include "mfcalib/core/point_cloud_io.hpp"

namespace mfcalib {
namespace {

namespace fs = std::filesystem;

const std::string kShared = MFCALIB_SHARED_DIR;

TEST(PointCloudIoReal, CompressedPandar64Capture) {
  const fs::path file = kShared + "/data/real/pjlab-p64-road-a/cloud.pcd";
  if (!fs::exists(file)) GTEST_SKIP() << "real capture not found: " << file;
  PointCloudReadReport report;
  const PointCloud c = readPointCloud(file, &report);
  EXPECT_EQ(report.format, "pcd binary_compressed");
  EXPECT_EQ(report.points_in_file, 101340u);
  // Counted independently (a separate LZF decoder): this capture has no non-finite points.
  EXPECT_EQ(report.dropped_non_finite, 0u);
  EXPECT_EQ(c.size() + report.dropped_non_finite, report.points_in_file);
  EXPECT_EQ(c.size(), 101340u);
  ASSERT_TRUE(c.hasIntensity());
  ASSERT_NE(c.field("ring"), nullptr);
  ASSERT_NE(c.field("timestamp"), nullptr);
  EXPECT_EQ(c.field("ring")->type, FieldType::kU16);
  EXPECT_EQ(c.field("timestamp")->type, FieldType::kF64);
  EXPECT_FLOAT_EQ(c.points[0].x(), -129.12721252441406f);
  EXPECT_FLOAT_EQ(c.points[0].y(), 7.275851249694824f);
  EXPECT_EQ(c.intensity[0], 40.0f);
  EXPECT_EQ(c.field("ring")->values[0], 38.0);
  EXPECT_DOUBLE_EQ(c.field("timestamp")->values[0], 1678066887.7009459);
  double ring_max = 0;
  for (double r : c.field("ring")->values) ring_max = std::max(ring_max, r);
  EXPECT_EQ(ring_max, 63.0);  // a 64-ring sensor
}

TEST(PointCloudIoReal, AsciiCapture) {
  const fs::path file = kShared + "/data/real/pjlab-p64-road-b/0.pcd";
  if (!fs::exists(file)) GTEST_SKIP() << "real capture not found: " << file;
  PointCloudReadReport report;
  const PointCloud c = readPointCloud(file, &report);
  EXPECT_EQ(report.format, "pcd ascii");
  EXPECT_EQ(report.points_in_file, 78238u);
  EXPECT_EQ(report.dropped_non_finite, 0u);
  EXPECT_EQ(c.size(), 78238u);
  ASSERT_TRUE(c.hasIntensity());
  EXPECT_TRUE(c.fields.empty());
  EXPECT_EQ(c.points[0], Eigen::Vector3f(21.647913f, 0.19822195f, -1.8524752f));
  EXPECT_EQ(c.intensity[0], 11.0f);
  EXPECT_EQ(c.points.back(), Eigen::Vector3f(8.4264965f, -0.11148447f, -1.9415526f));
}

}  // namespace
}  // namespace mfcalib
