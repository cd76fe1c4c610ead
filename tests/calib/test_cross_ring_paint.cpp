// Paint edges across the rings of a spinning LiDAR (cross_ring_paint.hpp), on a ray-cast road with a
// painted band across it (a stop line, a zebra crossing's stripe end): its two borders run along the
// rings, so no ring crosses them and only the step from one ring to the next finds them.
#include <gtest/gtest.h>

#include <cmath>

#include "mfcalib/calib/lidar_edges/lidar_edges.hpp"
#include "mfcalib/core/error.hpp"
#include "synthetic_scan.hpp"

namespace mfcalib::calib {
namespace {

const Eigen::Vector3d X = Eigen::Vector3d::UnitX(), Y = Eigen::Vector3d::UnitY(), Z = Eigen::Vector3d::UnitZ();

constexpr double kHeight = 1.8, kNear = 14.0, kFar = 16.0;  // m: the band from x = 14 to 16 m
constexpr int kRings = 81;
constexpr double kElMin = -12.0, kElMax = 4.0, kSpacingDeg = (kElMax - kElMin) / (kRings - 1);  // 0.2 deg

// The road 1.8 m below the sensor from x = 1 to 29 m, wider than the view; optionally the band
// (intensity 80 on asphalt at 10); a wall at x = 30 m.
std::vector<test::Rect> scene(bool band) {
  test::Rect road{Eigen::Vector3d(15, 0, -kHeight), X, Y, 14.0, 30.0, 10.f};
  if (band) {
    road.stripe_lo = kNear - 15.0;
    road.stripe_hi = kFar - 15.0;
    road.stripe_intensity = 80.f;
  }
  const test::Rect wall{Eigen::Vector3d(30, 0, 0), Y, Z, 20.0, 5.0, 40.f};
  return {road, wall};
}

PointCloud cloud(bool band) { return test::scan(scene(band), test::spinningScan(kRings, kElMin, kElMax)); }

LidarEdgeOptions options(bool cross_paint) {
  LidarEdgeOptions o;
  o.depth_continuous.enabled = false;
  o.spherical.ring.cross_paint = cross_paint;
  return o;
}

// The paint edges across rings: those that are not there with them switched off (the rings that
// cross the band's borders far out to the side find them along the ring too).
std::vector<LidarEdgePoint> acrossRings(const PointCloud& c, const LidarEdgeOptions& o) {
  LidarEdgeOptions o_off = o;
  o_off.spherical.ring.cross_paint = false;
  const LidarEdgeResult on = extractLidarEdges(c, o), off = extractLidarEdges(c, o_off);
  std::vector<LidarEdgePoint> out;
  for (const auto& e : on.edges.points) {
    bool along = false;
    for (const auto& f : off.edges.points) along = along || (f.point - e.point).norm() < 1e-12;
    if (!along) out.push_back(e);
  }
  EXPECT_EQ(on.edges.points.size(), off.edges.points.size() + out.size()) << "the other edges are unchanged";
  return out;
}

// How far apart two rings land on the road at horizontal distance rho: the border is only known to
// lie between them.
double groundGap(double rho) { return (rho * rho + kHeight * kHeight) / kHeight * kSpacingDeg * M_PI / 180.0; }

TEST(CrossRingPaint, BothBordersOfTheBandAreFoundBetweenTheirRings) {
  ASSERT_EQ(extractLidarEdges(cloud(true), options(true)).spherical.grid, ImageGrid::kRing);
  std::size_t near = 0, far = 0;
  for (const auto& e : acrossRings(cloud(true), options(true))) {
    ASSERT_EQ(e.type, EdgeType::kIntensity);
    const double border = std::abs(e.point.x() - kNear) < std::abs(e.point.x() - kFar) ? kNear : kFar;
    ++(border == kNear ? near : far);
    // Halfway between the last ring on one side of the border and the first on the other: within
    // half the rings' gap, which along the bearing is (rho^2 + h^2) / h times their spacing.
    const double c = std::cos(std::atan2(e.point.y(), e.point.x()));
    EXPECT_NEAR(e.point.x(), border, 0.5 * groundGap(border / c) * c + 0.02) << e.point.transpose();
    EXPECT_NEAR(e.point.z(), -kHeight, 0.05) << "on the road";
    EXPECT_GT(e.normal.dot(Z), 0.99) << "the road's normal, toward the sensor above it";
    // Along the ring: in the sensor's (and the camera's) angles within a few degrees of the border,
    // whose elevation changes slowly with the bearing.
    EXPECT_LT(std::abs(e.direction.z()), 0.01);
    const Eigen::Vector3d bearing = Eigen::Vector3d(e.point.x(), e.point.y(), 0.0).normalized();
    EXPECT_LT(std::abs(e.direction.dot(bearing)), 0.05) << "across the bearing, as the ring runs";
    EXPECT_NEAR(e.range, e.point.norm(), 1e-9);
  }
  // Each border spans the +-40 deg view: 400 columns of 0.2 deg, one point every cross_stride = 2.
  EXPECT_GE(near, 120u);
  EXPECT_GE(far, 120u);
  EXPECT_LE(near + far, 420u);
}

TEST(CrossRingPaint, PlainRoadGivesNoneEvenWhenOneLaserReadsBrighter) {
  PointCloud c = cloud(false);
  // Each laser of a spinning sensor has its own intensity response: one ring reading 3x brighter
  // than its neighbours everywhere is no paint.
  ASSERT_EQ(c.fields.size(), 1u);
  for (std::size_t i = 0; i < c.points.size(); ++i)
    if (c.fields[0].values[i] == 30) c.intensity[i] *= 3.0f;
  EXPECT_TRUE(acrossRings(c, options(true)).empty());
}

// Rings farther apart than cross_paint_max_spacing_deg leave the border's position too open: none.
TEST(CrossRingPaint, RingsTooFarApartGiveNone) {
  LidarEdgeOptions o = options(true);
  o.spherical.ring.cross_paint_max_spacing_deg = 0.15;
  EXPECT_TRUE(acrossRings(cloud(true), o).empty());
}

TEST(CrossRingPaint, OptionsAreChecked) {
  RingEdgeOptions o;
  o.cross_paint_max_spacing_deg = 0.0;
  EXPECT_THROW(o.check(), Error);
  o.cross_paint_max_spacing_deg = 6.0;
  EXPECT_THROW(o.check(), Error);
}

}  // namespace
}  // namespace mfcalib::calib
