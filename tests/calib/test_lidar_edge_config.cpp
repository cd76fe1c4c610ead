// The `lidar_edges:` block of a calibrator configuration file: keys reach the options, bad keys and
// values are refused with the file's name, and the effective options round-trip through JSON.
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>

#include "mfcalib/calib/io/calibrator_config.hpp"
#include "mfcalib/calib/io/lidar_edge_config.hpp"
#include "mfcalib/core/error.hpp"

using namespace mfcalib;
using namespace mfcalib::calib;

namespace {

std::string writeConfig(const std::string& name, const std::string& text) {
  const std::string path = ::testing::TempDir() + name;
  std::ofstream(path) << text;
  return path;
}

// The lidar_edges block of a YAML file, as the CLI gets it.
std::string lidarBlock(const std::string& yaml) {
  CalibratorOptions c;
  return applyCalibratorConfigFile(writeConfig("lidar_cfg.yaml", yaml), &c);
}

}  // namespace

TEST(LidarEdgeConfig, AppliesNestedKeys) {
  const std::string block = lidarBlock(R"(
matcher: {kappa: 8}
lidar_edges:
  max_range: 60
  depth_continuous: {voxel_size: 0.5, plane: {thickness: 0.015}, flatness: {min_width: 0.06}, flat_test: false}
  spherical:
    image: {resolution_deg: 0.2, ring_field: laser_id}
    depth: {jump_min: 0.2}
    ring: {paint_min_step: 10}
)");
  ASSERT_FALSE(block.empty());
  LidarEdgeOptions o;
  applyLidarEdgeConfig(block, "cfg.yaml", &o);
  EXPECT_EQ(o.max_range, 60.0);
  EXPECT_EQ(o.depth_continuous.voxel_size, 0.5);
  EXPECT_EQ(o.depth_continuous.plane.thickness, 0.015);
  EXPECT_EQ(o.depth_continuous.flatness.min_width, 0.06);
  EXPECT_FALSE(o.depth_continuous.flat_test);
  EXPECT_EQ(o.spherical.image.resolution_deg, 0.2);
  EXPECT_EQ(o.spherical.image.ring_field, "laser_id");
  EXPECT_EQ(o.spherical.depth.jump_min, 0.2);
  EXPECT_EQ(o.spherical.ring.paint_min_step, 10.0);
  // Untouched options keep their defaults.
  EXPECT_EQ(o.depth_continuous.plane.min_points, LidarEdgeOptions{}.depth_continuous.plane.min_points);
}

TEST(LidarEdgeConfig, JsonRoundTrip) {
  LidarEdgeOptions a;
  a.depth_continuous.voxel_size = 0.7;
  a.spherical.intensity.canny_high = 90.0;
  LidarEdgeOptions b;
  applyLidarEdgeConfig(lidarEdgeOptionsToJson(a), "round-trip", &b);
  EXPECT_EQ(lidarEdgeOptionsToJson(a), lidarEdgeOptionsToJson(b));
  EXPECT_EQ(b.depth_continuous.voxel_size, 0.7);
}

TEST(LidarEdgeConfig, RefusesUnknownKeysWrongTypesAndInvalidValues) {
  LidarEdgeOptions o;
  auto expectError = [&](const std::string& json_text, const std::string& needle) {
    try {
      applyLidarEdgeConfig(json_text, "cfg.yaml", &o);
      ADD_FAILURE() << "accepted: " << json_text;
    } catch (const Error& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find("cfg.yaml"), std::string::npos) << what;
      EXPECT_NE(what.find(needle), std::string::npos) << what;
    }
  };
  expectError(R"({"depth_continuous": {"voxel_sise": 0.5}})", "voxel_sise");
  expectError(R"({"depth_continuous": {"voxel_size": "big"}})", "voxel_size");
  expectError(R"({"depth_continuous": {"voxel_size": -1}})", "voxel_size");
  expectError(R"({"spherical": {"depth": {"outermost_points": 1.5}}})", "outermost_points");
  expectError(R"([1, 2])", "mapping");
  // A refused block leaves the options as they were.
  EXPECT_EQ(lidarEdgeOptionsToJson(o), lidarEdgeOptionsToJson(LidarEdgeOptions{}));
}
