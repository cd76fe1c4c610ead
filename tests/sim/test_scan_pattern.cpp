// Scan patterns: exact refraction, datasheet fields of view and point rates, spinning rings, coverage.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <set>

#include "mfcalib/core/error.hpp"
#include "mfcalib/core/lidar_model.hpp"
#include "mfcalib/sim/scan_pattern.hpp"

using namespace mfcalib;
using namespace mfcalib::sim;

namespace {
constexpr double kDeg = M_PI / 180.0;
}

TEST(Refract, ObeysSnellsLawAndStaysInThePlaneOfIncidence) {
  const Eigen::Vector3d n = Eigen::Vector3d(0.2, -0.3, 1.0).normalized();
  for (double angle_deg : {0.0, 10.0, 30.0, 60.0, 85.0}) {
    // A ray hitting the interface at `angle_deg` from the normal, in an arbitrary plane.
    const Eigen::Vector3d t = n.unitOrthogonal();
    const Eigen::Vector3d d = (-std::cos(angle_deg * kDeg) * n + std::sin(angle_deg * kDeg) * t).normalized();
    Eigen::Vector3d out;
    ASSERT_TRUE(refract(d, n, 1.0 / 1.51, &out));
    const double sin_i = d.cross(n).norm(), sin_t = out.cross(n).norm();
    EXPECT_NEAR(1.0 * sin_i, 1.51 * sin_t, 1e-12);
    EXPECT_NEAR(out.norm(), 1.0, 1e-12);
    EXPECT_NEAR(out.dot(d.cross(n)), 0.0, 1e-12);  // coplanar with d and n
    EXPECT_LT(out.dot(n), 0.0);                    // continues through the interface
  }
}

TEST(Refract, TotalInternalReflectionBeyondTheCriticalAngle) {
  const Eigen::Vector3d n = Eigen::Vector3d::UnitZ();
  const double critical = std::asin(1.0 / 1.51);
  Eigen::Vector3d out;
  const Eigen::Vector3d below(std::sin(critical - 0.01), 0.0, std::cos(critical - 0.01));
  const Eigen::Vector3d above(std::sin(critical + 0.01), 0.0, std::cos(critical + 0.01));
  EXPECT_TRUE(refract(below, n, 1.51, &out));
  EXPECT_FALSE(refract(above, n, 1.51, &out));
}

TEST(Risley, SinglePrismDeviationMatchesTheClosedForm) {
  // One wedge, inclined face first, ray along the axis: refraction at the inclined face (incidence
  // = wedge angle a), then at the flat exit face. Closed form for the exit angle from the axis:
  // inside, the ray makes angle a - asin(sin(a)/n) with the axis; out: asin(n sin(that)).
  LidarModel m = lidarModel("mid40");
  m.prisms.resize(1);
  m.incident_beams = {Eigen::Vector3d::UnitX()};
  const RisleyPattern p(m);
  Eigen::Vector3d d;
  ASSERT_TRUE(p.deflect(0, 0.0, &d));
  const double a = m.prisms[0].wedge_deg * kDeg, n = m.prisms[0].refractive_index;
  const double inside = a - std::asin(std::sin(a) / n);
  const double expected = std::asin(n * std::sin(inside));
  EXPECT_NEAR(std::acos(d.x()), expected, 1e-12);
  // The thin-prism value (n - 1) a differs by far more than the test tolerance (sensor-facts.md).
  EXPECT_GT(std::abs((n - 1.0) * a - expected), 0.2 * kDeg);
}

struct FovCase {
  const char* model;
  double h_deg, v_deg;
};

class DatasheetFov : public ::testing::TestWithParam<FovCase> {};

TEST_P(DatasheetFov, WithinTwoPercentOfTheTableAndRateWithinTwoPercent) {
  const FovCase c = GetParam();
  const LidarModel& m = lidarModel(c.model);
  EXPECT_DOUBLE_EQ(m.fov_horizontal_deg, c.h_deg);
  EXPECT_DOUBLE_EQ(m.fov_vertical_deg, c.v_deg);
  const auto pattern = ScanPattern::create(m);
  const FovResult f = measureFov(*pattern, 2.0);
  EXPECT_NEAR(f.horizontal_deg, m.fov_horizontal_deg, 0.02 * m.fov_horizontal_deg) << c.model;
  EXPECT_NEAR(f.vertical_deg, m.fov_vertical_deg, 0.02 * m.fov_vertical_deg) << c.model;
  EXPECT_EQ(f.invalid_pulses, 0u);
  EXPECT_NEAR(f.measured_rate, m.points_per_second, 0.02 * m.points_per_second) << c.model;
  // Channels fire in turn.
  std::set<int> channels;
  for (std::uint64_t i = 0; i < 100; ++i) channels.insert(pattern->pulse(i).channel);
  EXPECT_EQ(static_cast<int>(channels.size()), m.channels());
}

INSTANTIATE_TEST_SUITE_P(Livox, DatasheetFov,
                         ::testing::Values(FovCase{"avia", 70.4, 77.2}, FovCase{"mid40", 38.4, 38.4},
                                           FovCase{"mid70", 70.4, 70.4}, FovCase{"horizon", 81.7, 25.1}));

TEST(Risley, PulsesAreAFunctionOfTheirIndexOnly) {
  const auto p = ScanPattern::create(lidarModel("avia"));
  const PulseDirection a = p->pulse(1234567), b = p->pulse(1234567);
  EXPECT_EQ(a.direction, b.direction);
  EXPECT_DOUBLE_EQ(a.time_s, 1234567.0 / 240000.0);
  // Non-repetitive: the pattern does not come back after Livox's 4 s replay table, or after 1 s.
  for (double shift_s : {1.0, 4.0}) {
    const PulseDirection c = p->pulse(1234567 + static_cast<std::uint64_t>(shift_s * 240000));
    EXPECT_GT((c.direction - a.direction).norm(), 1e-3);
  }
}

TEST(Spinning, RingsAndAzimuthStep) {
  const LidarModel& m = lidarModel("spin16");
  ASSERT_EQ(m.ring_elevations_deg.size(), 16u);
  EXPECT_DOUBLE_EQ(m.ring_elevations_deg.front(), 15.0);
  EXPECT_DOUBLE_EQ(m.ring_elevations_deg.back(), -15.0);
  const auto p = ScanPattern::create(m);
  for (int ring = 0; ring < 16; ++ring) {
    const Eigen::Vector2d ae = azimuthElevationDeg(p->pulse(static_cast<std::uint64_t>(ring)).direction);
    EXPECT_NEAR(ae.y(), 15.0 - 2.0 * ring, 1e-9);
    EXPECT_NEAR(ae.x(), 0.0, 1e-9);
  }
  // Next column: 0.2 deg clockwise (negative azimuth) at 10 Hz and 1800 columns per turn.
  EXPECT_NEAR(azimuthElevationDeg(p->pulse(16).direction).x(), -0.2, 1e-9);
  const FovResult f = measureFov(*p, 0.1);
  EXPECT_NEAR(f.vertical_deg, 30.0, 1e-9);
  EXPECT_NEAR(f.measured_rate, m.points_per_second, 0.02 * m.points_per_second);

  const LidarModel& p64 = lidarModel("spin64");
  ASSERT_EQ(p64.ring_elevations_deg.size(), 64u);
  EXPECT_NEAR(p64.ring_elevations_deg.front(), 14.9, 1e-9);
  EXPECT_NEAR(p64.ring_elevations_deg.back(), -24.9, 1e-9);
  // Finer near the horizon than at the top.
  EXPECT_LT(p64.ring_elevations_deg[20] - p64.ring_elevations_deg[21],
            p64.ring_elevations_deg[0] - p64.ring_elevations_deg[1]);
  EXPECT_EQ(lidarModel("spin128").ring_elevations_deg.size(), 128u);
  EXPECT_EQ(lidarModel("spin32").ring_elevations_deg.size(), 32u);
}

TEST(Coverage, GrowsWithIntegrationTimeTowardsTheWholeField) {
  const auto p = ScanPattern::create(lidarModel("mid40"));
  CoverageOptions o;
  o.cell_deg = 0.5;
  o.times_s = {0.05, 0.2, 1.0};
  o.fov_horizontal_deg = 38.4;
  o.fov_vertical_deg = 38.4;
  const CoverageResult c = measureCoverage(*p, o);
  ASSERT_EQ(c.curve.size(), 3u);
  EXPECT_GT(c.cells_in_fov, 4000u);
  for (std::size_t i = 1; i < c.curve.size(); ++i) EXPECT_GT(c.curve[i].fraction, c.curve[i - 1].fraction);
  EXPECT_GT(c.curve.back().fraction, 0.9);
  EXPECT_LE(c.curve.back().fraction, 1.0);
  EXPECT_EQ(c.curve.back().pulses, 100000u);
}

TEST(LidarModelTable, KnownNamesAndCheck) {
  for (const std::string& name : lidarModelNames()) EXPECT_NO_THROW(lidarModel(name).check()) << name;
  EXPECT_THROW(lidarModel("vlp1000"), Error);
  LidarModel bad = lidarModel("avia");
  bad.prisms.clear();
  EXPECT_THROW(bad.check(), Error);
  EXPECT_NEAR(lidarModel("avia").pulseResolutionM(), 0.5996, 1e-3);
  EXPECT_NEAR(lidarModel("avia").beam.sigmaVerticalRad(), 2.075e-3, 1e-5);
  EXPECT_NEAR(lidarModel("avia").beam.sigmaHorizontalRad(), 0.2224e-3, 1e-6);
}
