// Waveform echoes, return modes, the reflectivity byte and the beam's sub-ray sampling.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>

#include "mfcalib/core/error.hpp"
#include "mfcalib/core/lidar_model.hpp"
#include "mfcalib/sim/beam.hpp"
#include "mfcalib/sim/echo.hpp"

using namespace mfcalib;
using namespace mfcalib::sim;

namespace {

/// n sub-rays of equal energy split between two ranges: a fraction `f` at r1, the rest at r2.
std::vector<SubRayReturn> twoSurfaces(double r1, double r2, double f, double total, int n = 64) {
  std::vector<SubRayReturn> v;
  const int n1 = static_cast<int>(std::lround(f * n));
  for (int k = 0; k < n; ++k) v.push_back({k < n1 ? r1 : r2, total / n, k < n1 ? 1u : 2u, k});
  return v;
}

}  // namespace

TEST(Echo, OneSurfaceGivesOneEchoAtItsRangeWithItsEnergy) {
  EchoOptions o;
  std::vector<SubRayReturn> r = twoSurfaces(12.34, 12.34, 1.0, 0.003);
  std::vector<Echo> e;
  detectEchoes(r, o, &e);
  ASSERT_EQ(e.size(), 1u);
  EXPECT_NEAR(e[0].range, 12.34, 1e-9);
  EXPECT_NEAR(e[0].amplitude, 0.003, 1e-12);
  EXPECT_EQ(e[0].object_id, 1u);
}

TEST(Echo, SurfacesFarApartGiveTwoEchoesAtTheirRanges) {
  EchoOptions o;  // 4 ns: c tau / 2 = 0.6 m
  std::vector<SubRayReturn> r = twoSurfaces(10.0, 12.0, 0.25, 0.01);
  std::vector<Echo> e;
  detectEchoes(r, o, &e);
  ASSERT_EQ(e.size(), 2u);
  EXPECT_NEAR(e[0].range, 10.0, 1e-4);
  EXPECT_NEAR(e[1].range, 12.0, 1e-4);
  EXPECT_NEAR(e[0].amplitude, 0.0025, 1e-9);
  EXPECT_NEAR(e[1].amplitude, 0.0075, 1e-9);
  EXPECT_EQ(e[0].object_id, 1u);
  EXPECT_EQ(e[1].object_id, 2u);
}

TEST(Echo, SurfacesCloserThanThePulseResolutionMergeBetweenThem) {
  EchoOptions o;
  const double gap = 0.2;  // well below c tau / 2 = 0.6 m
  std::vector<SubRayReturn> r = twoSurfaces(10.0, 10.0 + gap, 0.5, 0.01);
  std::vector<Echo> e;
  detectEchoes(r, o, &e);
  ASSERT_EQ(e.size(), 1u);
  // Equal energies: the merged peak is exactly midway (symmetry).
  EXPECT_NEAR(e[0].range, 10.0 + gap / 2, 1e-6);
  // Its height: two Gaussians of sigma s at +-gap/2.
  const double s = o.rangeSigmaM();
  EXPECT_NEAR(e[0].amplitude, 0.01 * std::exp(-0.5 * std::pow(gap / 2 / s, 2)), 1e-8);
  // Unequal energies pull the peak towards the stronger surface.
  r = twoSurfaces(10.0, 10.0 + gap, 0.25, 0.01);
  detectEchoes(r, o, &e);
  ASSERT_EQ(e.size(), 1u);
  EXPECT_GT(e[0].range, 10.0 + gap / 2);
  EXPECT_LT(e[0].range, 10.0 + gap);
}

TEST(Echo, SeparationThresholdIsAboutTwoPulseSigmas) {
  // Two equal Gaussians are bimodal exactly when their distance exceeds 2 sigma.
  EchoOptions o;
  const double s = o.rangeSigmaM();
  std::vector<Echo> e;
  std::vector<SubRayReturn> r = twoSurfaces(10.0, 10.0 + 1.9 * s, 0.5, 0.01);
  detectEchoes(r, o, &e);
  EXPECT_EQ(e.size(), 1u);
  r = twoSurfaces(10.0, 10.0 + 2.2 * s, 0.5, 0.01);
  detectEchoes(r, o, &e);
  EXPECT_EQ(e.size(), 2u);
}

TEST(Echo, DetectionThreshold) {
  EchoOptions o;
  o.detection_threshold = 1e-4;
  std::vector<Echo> e;
  std::vector<SubRayReturn> r = twoSurfaces(10.0, 20.0, 0.5, 1.9e-4);  // 0.95e-4 each
  detectEchoes(r, o, &e);
  EXPECT_TRUE(e.empty());
  r = twoSurfaces(10.0, 20.0, 0.6, 1.9e-4);  // 1.14e-4 and 0.76e-4
  detectEchoes(r, o, &e);
  ASSERT_EQ(e.size(), 1u);
  EXPECT_NEAR(e[0].range, 10.0, 1e-4);
  o.detection_threshold = 0.0;
  EXPECT_THROW(o.check(), Error);
}

TEST(Echo, ReturnModes) {
  std::vector<Echo> e = {{10.0, 1.0, 1, 0}, {15.0, 3.0, 2, 1}, {20.0, 2.0, 3, 2}};
  std::vector<int> s;
  selectReturns(e, ReturnMode::kStrongest, &s);
  EXPECT_EQ(s, std::vector<int>({1}));
  selectReturns(e, ReturnMode::kFirst, &s);
  EXPECT_EQ(s, std::vector<int>({0}));
  selectReturns(e, ReturnMode::kDual, &s);
  EXPECT_EQ(s, std::vector<int>({0, 1}));
  e[0].amplitude = 5.0;
  selectReturns(e, ReturnMode::kDual, &s);
  EXPECT_EQ(s, std::vector<int>({0}));
  EXPECT_EQ(parseReturnMode("dual"), ReturnMode::kDual);
  EXPECT_THROW(parseReturnMode("last"), Error);
}

TEST(Echo, LivoxReflectivityByte) {
  EXPECT_EQ(livoxReflectivityByte(0.5 / 100.0, 10.0, 20.0), 75.0);  // 50% diffuse
  EXPECT_EQ(livoxReflectivityByte(1.0 / 400.0, 20.0, 20.0), 150.0);
  EXPECT_EQ(livoxReflectivityByte(20.0 / 100.0, 10.0, 20.0), 255.0);  // retro at full gain
  const double mid = livoxReflectivityByte(4.0 / 100.0, 10.0, 20.0);
  EXPECT_GT(mid, 151.0);
  EXPECT_LT(mid, 255.0);
  EXPECT_EQ(livoxReflectivityByte(0.0, 10.0, 20.0), 0.0);
}

TEST(Beam, SubRaysSampleTheEllipticalGaussian) {
  const BeamModel& beam = lidarModel("avia").beam;
  BeamSamplingOptions o;
  o.sub_rays = 256;
  const BeamSampler s(beam, o);
  ASSERT_EQ(s.size(), 256);
  std::vector<SubRayOffset> off(256);
  // Averaged over pulses (random rotations) the second moments are the footprint's sigmas.
  double vv = 0, hh = 0, vh = 0, mean_v = 0, wsum = 0;
  const int pulses = 200;
  for (int p = 0; p < pulses; ++p) {
    s.offsets(7, static_cast<std::uint64_t>(p), off.data());
    for (const SubRayOffset& x : off) {
      vv += x.weight * x.along_vertical * x.along_vertical;
      hh += x.weight * x.along_horizontal * x.along_horizontal;
      vh += x.weight * x.along_vertical * x.along_horizontal;
      mean_v += x.weight * x.along_vertical;
      wsum += x.weight;
    }
  }
  EXPECT_NEAR(wsum, pulses, 1e-9);
  EXPECT_NEAR(std::sqrt(vv / pulses), beam.sigmaVerticalRad(), 0.03 * beam.sigmaVerticalRad());
  EXPECT_NEAR(std::sqrt(hh / pulses), beam.sigmaHorizontalRad(), 0.03 * beam.sigmaHorizontalRad());
  EXPECT_NEAR(vh / pulses, 0.0, 0.02 * beam.sigmaVerticalRad() * beam.sigmaHorizontalRad());
  EXPECT_NEAR(mean_v / pulses, 0.0, 0.02 * beam.sigmaVerticalRad());
  // The same (seed, pulse) gives the same rotation; another pulse another one.
  std::vector<SubRayOffset> a(256), b(256);
  s.offsets(7, 3, a.data());
  s.offsets(7, 3, b.data());
  EXPECT_EQ(a[5].along_vertical, b[5].along_vertical);
  s.offsets(7, 4, b.data());
  EXPECT_NE(a[5].along_vertical, b[5].along_vertical);
}

// What the inflation depends on: the share of the pulse energy beyond an edge at offset x. With the
// default 32 sub-rays, averaged over pulses, it follows the Gaussian tail (the echo model's law).
TEST(Beam, DefaultSubRaysPutTheGaussianShareBeyondAnEdge) {
  const BeamModel& beam = lidarModel("avia").beam;
  const BeamSampler s(beam, BeamSamplingOptions{});
  ASSERT_EQ(s.size(), 32);
  std::vector<SubRayOffset> off(32);
  for (double x : {0.0, 0.39, 1.0, 1.5, 2.0}) {
    double beyond = 0.0;
    const int pulses = 2000;
    for (int p = 0; p < pulses; ++p) {
      s.offsets(1, static_cast<std::uint64_t>(p), off.data());
      for (const SubRayOffset& q : off)
        if (q.along_vertical > x * beam.sigmaVerticalRad()) beyond += q.weight;
    }
    EXPECT_NEAR(beyond / pulses, 0.5 * std::erfc(x / std::sqrt(2.0)), 0.004) << "offset " << x << " sigma";
  }
}

TEST(Beam, FootprintAxesFollowElevation) {
  BeamModel beam = lidarModel("avia").beam;
  const BeamSampler s(beam, {});
  const Eigen::Vector3d d = Eigen::Vector3d(1.0, 0.3, 0.4).normalized();
  Eigen::Vector3d v, h;
  s.axes(d, &v, &h);
  EXPECT_NEAR(v.dot(d), 0.0, 1e-12);
  EXPECT_NEAR(h.dot(d), 0.0, 1e-12);
  EXPECT_NEAR(v.dot(h), 0.0, 1e-12);
  EXPECT_NEAR(v.dot(d.cross(Eigen::Vector3d::UnitZ())), 0.0, 1e-12);  // in the plane of d and z
  EXPECT_GT(v.z(), 0.0);
  // Sub-ray directions lie within a few sigma of the central ray.
  std::vector<Eigen::Vector3d> dirs(32);
  std::vector<double> w(32);
  s.directions(d, 1, 1, dirs.data(), w.data());
  for (const Eigen::Vector3d& x : dirs) {
    EXPECT_NEAR(x.norm(), 1.0, 1e-12);
    EXPECT_LT(std::acos(std::min(1.0, x.dot(d))), 4.0 * beam.sigmaVerticalRad());
  }
  // A 90 degree orientation swaps the axes.
  beam.orientation_deg = 90.0;
  const BeamSampler s90(beam, {});
  Eigen::Vector3d v90, h90;
  s90.axes(d, &v90, &h90);
  EXPECT_NEAR(v90.dot(h), 1.0, 1e-12);
}

// The refined pulses' sampler (lidar_sim.hpp: edge_rim_share): half the sub-rays on the rim of the
// clipped footprint, weighted by their strata. Weights sum to 1, the rim's sub-rays lie between 2
// sigma and the clip, and the energy beyond an edge near the clip follows the clipped Gaussian.
TEST(Beam, RimWeightedSubRaysSampleTheClippedFootprintsRim) {
  const BeamModel& beam = lidarModel("avia").beam;
  BeamSamplingOptions o;
  o.sub_rays = 256;
  o.rim_share = 0.5;
  const BeamSampler s(beam, o);
  ASSERT_EQ(s.size(), 256);
  std::vector<SubRayOffset> off(256);
  s.offsets(1, 0, off.data());
  const double R = beam.tail_sigmas, F = 1.0 - std::exp(-0.5 * R * R);
  double wsum = 0.0;
  for (int i = 0; i < 256; ++i) {
    const SubRayOffset& q = off[static_cast<std::size_t>(i)];
    wsum += q.weight;
    const double rho = std::hypot(q.along_vertical / beam.sigmaVerticalRad(), q.along_horizontal / beam.sigmaHorizontalRad());
    if (i >= 128) {
      EXPECT_GT(rho, 2.0);
      EXPECT_LT(rho, R);
      EXPECT_NEAR(q.weight, (std::exp(-2.0) - std::exp(-0.5 * R * R)) / F / 128, 1e-12);
    } else {
      EXPECT_LT(rho, 2.0);
    }
  }
  EXPECT_NEAR(wsum, 1.0, 1e-12);
  // Energy beyond x sigma, against a fine grid over the clipped disc.
  for (double x : {1.0, 2.0, 2.6, 2.85}) {
    double on = 0.0, all = 0.0;
    for (double a = -R + 0.0025; a < R; a += 0.005)
      for (double b = -R + 0.0025; b < R; b += 0.005) {
        if (a * a + b * b > R * R) continue;
        const double w = std::exp(-0.5 * (a * a + b * b));
        all += w;
        if (a > x) on += w;
      }
    double beyond = 0.0;
    const int pulses = 4000;
    for (int p = 0; p < pulses; ++p) {
      s.offsets(1, static_cast<std::uint64_t>(p), off.data());
      for (const SubRayOffset& q : off)
        if (q.along_vertical > x * beam.sigmaVerticalRad()) beyond += q.weight;
    }
    EXPECT_NEAR(beyond / pulses, on / all, 0.03 * on / all + 2e-6) << "offset " << x << " sigma";
  }
  o.rim_share = 0.95;
  EXPECT_THROW(BeamSampler(beam, o), Error);
}
