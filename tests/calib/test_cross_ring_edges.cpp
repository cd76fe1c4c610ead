// Depth edges across the rings of a spinning LiDAR (cross_ring_edges.hpp), on a ray-cast scene
// with known geometry: a car-sized box on a road in front of a far wall.
#include <gtest/gtest.h>

#include <cmath>

#include "mfcalib/calib/lidar_edges/lidar_edges.hpp"
#include "mfcalib/core/error.hpp"
#include "synthetic_scan.hpp"

namespace mfcalib::calib {
namespace {

const Eigen::Vector3d X = Eigen::Vector3d::UnitX(), Y = Eigen::Vector3d::UnitY(), Z = Eigen::Vector3d::UnitZ();

constexpr double kBoxX = 10.0, kBoxTop = -0.3, kRingSpacingDeg = 16.0 / 59.0;

// The road 1.8 m below the sensor from x = 1 to 29 m (wider than the view: a road that ended
// beside it would have a real edge there), a box facing the sensor at x = 10 m (2 m
// wide, its top 0.3 m below the sensor), a wall at x = 30 m behind both.
std::vector<test::Rect> scene() {
  const test::Rect road{Eigen::Vector3d(15, 0, -1.8), Y, X, 30.0, 14.0, 10.f};
  const test::Rect box{Eigen::Vector3d(kBoxX, 0, -1.05), Y, Z, 1.0, 0.75, 50.f};
  const test::Rect wall{Eigen::Vector3d(30, 0, 0), Y, Z, 20.0, 5.0, 40.f};
  return {road, box, wall};
}

test::ScanSpec spinning() { return test::spinningScan(60, -12, 4); }

LidarEdgeOptions options(bool cross) {
  LidarEdgeOptions o;
  o.depth_continuous.enabled = false;
  o.spherical.ring.cross_edges = cross;
  return o;
}

bool acrossRings(const LidarEdgePoint& e) {
  return e.type == EdgeType::kDepthDiscontinuous && std::abs(e.outward.z()) > 0.9;
}

TEST(CrossRingEdges, TheBoxTopIsFoundAtItsHeightAndTheRoadGivesNone) {
  const PointCloud cloud = test::scan(scene(), spinning());
  const LidarEdgeResult res = extractLidarEdges(cloud, options(true));
  ASSERT_EQ(res.spherical.grid, ImageGrid::kRing);
  std::size_t n = 0;
  double sum_dz = 0.0;
  for (const auto& e : res.edges.points) {
    if (!acrossRings(e)) continue;
    ++n;
    // On the box's top (not on the road, whose next ring is farther by metres but on the road).
    EXPECT_NEAR(e.point.x(), kBoxX, 0.1) << e.point.transpose();
    EXPECT_LT(std::abs(e.point.y()), 1.05) << e.point.transpose();
    // Halfway between the last ring on the box and the first beyond it: within half a spacing.
    const double half = 0.5 * kRingSpacingDeg * M_PI / 180.0 * e.range;
    EXPECT_NEAR(e.point.z(), kBoxTop, half + 0.02) << e.point.transpose();
    sum_dz += e.point.z() - kBoxTop;
    EXPECT_GT(e.outward.dot(Z), 0.9) << "the background lies above the top";
    EXPECT_GT(std::abs(e.direction.dot(Y)), 0.95) << "the top runs across the view";
    EXPECT_NEAR(e.bg_range, 30.0 / std::cos(std::atan2(e.point.y(), 30.0)), 1.0);
    EXPECT_NEAR(e.fg_intensity, 50.0, 3.0);
    EXPECT_FALSE(e.bg_absent);
  }
  // 2 m at 10 m is 11.5 deg: 57 columns of 0.2 deg, one point every cross_stride = 2 columns.
  EXPECT_GE(n, 20u);
  EXPECT_LE(n, 30u);
  if (n > 0) {
    EXPECT_LT(std::abs(sum_dz / n), 0.5 * kRingSpacingDeg * M_PI / 180.0 * kBoxX) << "mean height off the top";
  }
}

TEST(CrossRingEdges, TheyCanBeSwitchedOffAndLeaveTheOtherEdgesAlone) {
  const PointCloud cloud = test::scan(scene(), spinning());
  const LidarEdgeResult on = extractLidarEdges(cloud, options(true));
  const LidarEdgeResult off = extractLidarEdges(cloud, options(false));
  std::size_t cross_on = 0, other_on = 0, other_off = 0;
  for (const auto& e : on.edges.points) (acrossRings(e) ? cross_on : other_on) += 1;
  for (const auto& e : off.edges.points) {
    EXPECT_FALSE(acrossRings(e)) << e.point.transpose();
    ++other_off;
  }
  EXPECT_GT(cross_on, 0u);
  EXPECT_EQ(other_on, other_off);
}

// Rings farther apart than cross_max_spacing_deg leave the edge's height too open: none.
TEST(CrossRingEdges, RingsTooFarApartGiveNone) {
  const PointCloud cloud = test::scan(scene(), spinning());
  LidarEdgeOptions o = options(true);
  o.spherical.ring.cross_max_spacing_deg = 0.2;
  for (const auto& e : extractLidarEdges(cloud, o).edges.points) EXPECT_FALSE(acrossRings(e));
}

TEST(CrossRingEdges, OptionsAreChecked) {
  RingEdgeOptions o;
  o.cross_min_run = 1;
  EXPECT_THROW(o.check(), Error);
  o = RingEdgeOptions{};
  o.cross_max_spacing_deg = 0.0;
  EXPECT_THROW(o.check(), Error);
  o = RingEdgeOptions{};
  o.cross_stride = 0;
  EXPECT_THROW(o.check(), Error);
  o = RingEdgeOptions{};
  o.cross_surface_m = 0.0;
  EXPECT_THROW(o.check(), Error);
}

}  // namespace
}  // namespace mfcalib::calib
