// The LiDAR simulator against closed-form answers: range noise on a plane, the inflation band's
// width across both beam axes (first and strongest return), bleeding below the pulse resolution
// and not above it, thread-count independence, and the Embree scene path.
#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <cmath>
#include <cstdio>

#include "analytic_caster.hpp"
#include "gltf_test_util.hpp"
#include "mfcalib/core/lidar_model.hpp"
#include "mfcalib/sim/lidar_sim.hpp"
#include "mfcalib/sim/scene.hpp"

using namespace mfcalib;
using namespace mfcalib::sim;
using mfcalib::test::AnalyticCaster;
using mfcalib::test::wall;

namespace {

const double* col(const PointCloud& c, const char* name) { return c.field(name)->values.data(); }

/// A sweep of directions across the edge through the x axis: azimuth (vertical edge) or elevation
/// (horizontal edge) from -half to +half in `steps`, repeated `rows` times (each repetition has new
/// pulse indices, hence new random beam rotations).
std::vector<Eigen::Vector3d> sweep(bool horizontal_edge, double half_rad, int steps) {
  std::vector<Eigen::Vector3d> d;
  for (int i = 0; i < steps; ++i) {
    const double a = -half_rad + 2.0 * half_rad * (i + 0.5) / steps;
    d.push_back(horizontal_edge ? Eigen::Vector3d(std::cos(a), 0.0, std::sin(a))
                                : Eigen::Vector3d(std::cos(a), std::sin(a), 0.0));
  }
  return d;
}

struct BandResult {
  double width_sigmas = 0.0;  ///< measured inflation width / footprint sigma across the edge
  std::size_t inflation_labels = 0, foreground_beyond_edge = 0;
};

/// Board (object 1) at d_fg covering the negative side of the edge, wall (object 2) at d_bg.
BandResult measureBand(bool horizontal_edge, ReturnMode mode, float rho_fg, float rho_bg, double d_fg, double d_bg,
                       double threshold) {
  const LidarModel& m = lidarModel("avia");
  const double sigma = horizontal_edge ? m.beam.sigmaVerticalRad() : m.beam.sigmaHorizontalRad();
  AnalyticCaster caster;
  caster.rects = {wall(d_fg, rho_fg, 1, -1, horizontal_edge), wall(d_bg, rho_bg, 2)};
  const int steps = 600, rows = 8;
  const double half = 6.0 * sigma;
  const ListPattern pattern(sweep(horizontal_edge, half, steps), 1e5);
  LidarSimOptions o;
  o.sub_rays = 256;
  o.return_mode = mode;
  o.range_sigma_m = 0.0;
  o.detection_threshold = threshold;
  o.integration_time_s = steps * rows / 1e5;
  const LidarSimResult r = simulateLidar(caster, m, pattern, Isometry3d::Identity(), o);
  EXPECT_EQ(r.pulses, static_cast<std::uint64_t>(steps * rows));
  const double step = 2.0 * half / steps;
  BandResult b;
  const double* object = col(r.cloud, "object");
  const double* label = col(r.cloud, "label");
  for (std::size_t i = 0; i < r.cloud.size(); ++i) {
    const Eigen::Vector3f& p = r.cloud.points[i];
    const double angle = horizontal_edge ? std::atan2(p.z(), p.x()) : std::atan2(p.y(), p.x());
    if (angle > 0.0 && object[i] == 1.0) {
      ++b.foreground_beyond_edge;
      b.inflation_labels += label[i] == kLabelInflation;
    }
  }
  b.width_sigmas = b.foreground_beyond_edge * step / rows / sigma;
  std::printf("  %s edge, %s return, fg %.0f m: inflation band %.3f sigma = %.2f mm\n",
              horizontal_edge ? "horizontal (wide axis)" : "vertical (narrow axis)", returnModeName(mode).c_str(),
              d_fg, b.width_sigmas, 1e3 * b.width_sigmas * sigma * d_fg);
  return b;
}

/// Inverse of std::erfc on (0, 2) by bisection (erfc is decreasing).
double erfcinv(double y) {
  double lo = -6.0, hi = 6.0;
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (lo + hi);
    (std::erfc(mid) > y ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

}  // namespace

class InflationBand : public ::testing::TestWithParam<bool> {};

TEST_P(InflationBand, FirstReturnMatchesTheFootprintErfcAgainstTheThreshold) {
  const bool horizontal_edge = GetParam();  // true: across the wide 0.28 deg axis
  const double d_fg = 10.0, rho_fg = 0.8, f_th = 0.1;
  const double threshold = f_th * rho_fg / (d_fg * d_fg);
  const BandResult b = measureBand(horizontal_edge, ReturnMode::kFirst, 0.8f, 0.5f, d_fg, 20.0, threshold);
  // x_inf = sqrt(2) s erfcinv(2 f_th)  (sensor-facts.md), in units of s.
  const double expected = std::sqrt(2.0) * erfcinv(2.0 * f_th);
  EXPECT_NEAR(b.width_sigmas, expected, 0.2 * expected);
  EXPECT_EQ(b.inflation_labels, b.foreground_beyond_edge);
}

TEST_P(InflationBand, StrongestReturnMatchesTheEnergyBalance) {
  const bool horizontal_edge = GetParam();
  // Foreground ten times brighter at half the background's range (the sensor-facts example).
  const double d_fg = 10.0, d_bg = 20.0, rho_fg = 0.8, rho_bg = 0.08;
  const BandResult b = measureBand(horizontal_edge, ReturnMode::kStrongest, 0.8f, 0.08f, d_fg, d_bg, 1e-7);
  // Foreground wins while f rho_fg / d_fg^2 > (1 - f) rho_bg / d_bg^2.
  const double k = (rho_bg / (d_bg * d_bg)) / (rho_fg / (d_fg * d_fg));
  const double f_star = k / (1.0 + k);
  const double expected = std::sqrt(2.0) * erfcinv(2.0 * f_star);
  EXPECT_NEAR(expected, 1.97, 0.01);
  EXPECT_NEAR(b.width_sigmas, expected, 0.2 * expected);
  EXPECT_EQ(b.inflation_labels, b.foreground_beyond_edge);
}

INSTANTIATE_TEST_SUITE_P(BothBeamAxes, InflationBand, ::testing::Values(false, true),
                         [](const auto& info) { return info.param ? "WideAxis" : "NarrowAxis"; });

TEST(InflationBand, TenTimesWiderAcrossTheWideAxisAndGrowingWithRange) {
  const LidarModel& m = lidarModel("avia");
  const double ratio = m.beam.sigmaVerticalRad() / m.beam.sigmaHorizontalRad();
  EXPECT_NEAR(ratio, 0.28 / 0.03, 1e-9);
  const BandResult wide = measureBand(true, ReturnMode::kStrongest, 0.8f, 0.08f, 10.0, 20.0, 1e-7);
  const BandResult narrow = measureBand(false, ReturnMode::kStrongest, 0.8f, 0.08f, 10.0, 20.0, 1e-7);
  // Bands in angle: metres = angle x range, so the metric width grows linearly with range.
  const double wide_m_10 = wide.width_sigmas * m.beam.sigmaVerticalRad() * 10.0;
  const double narrow_m_10 = narrow.width_sigmas * m.beam.sigmaHorizontalRad() * 10.0;
  EXPECT_NEAR(wide_m_10 / narrow_m_10, ratio, 0.2 * ratio);
  EXPECT_NEAR(wide_m_10, 0.041, 0.2 * 0.041);  // about 41 mm at 10 m (sensor-facts.md)
  const BandResult far = measureBand(true, ReturnMode::kStrongest, 0.8f, 0.08f, 20.0, 40.0, 1e-8);
  const double wide_m_20 = far.width_sigmas * m.beam.sigmaVerticalRad() * 20.0;
  EXPECT_NEAR(wide_m_20 / wide_m_10, 2.0, 0.2 * 2.0);
}

namespace {

struct BleedResult {
  std::size_t bleeding = 0, two_echo_points = 0, points = 0;
  double min_bleed_range = 1e9, max_bleed_range = -1e9;
};

BleedResult bleed(double gap, ReturnMode mode) {
  const LidarModel& m = lidarModel("avia");
  AnalyticCaster caster;
  caster.rects = {wall(10.0, 0.5f, 1, -1, true), wall(10.0 + gap, 0.5f, 2)};
  const double sigma = m.beam.sigmaVerticalRad();
  const int steps = 400, rows = 4;
  const ListPattern pattern(sweep(true, 4.0 * sigma, steps), 1e5);
  LidarSimOptions o;
  o.sub_rays = 64;
  o.return_mode = mode;
  o.range_sigma_m = 0.0;
  o.integration_time_s = steps * rows / 1e5;
  const LidarSimResult r = simulateLidar(caster, m, pattern, Isometry3d::Identity(), o);
  BleedResult b;
  b.points = r.cloud.size();
  const double* label = col(r.cloud, "label");
  const double* echoes = col(r.cloud, "echoes");
  for (std::size_t i = 0; i < r.cloud.size(); ++i) {
    if (echoes[i] >= 2) ++b.two_echo_points;
    if (label[i] != kLabelBleeding) continue;
    ++b.bleeding;
    const double range = r.cloud.points[i].norm();
    b.min_bleed_range = std::min(b.min_bleed_range, range);
    b.max_bleed_range = std::max(b.max_bleed_range, range);
  }
  EXPECT_EQ(r.label_counts[kLabelBleeding], b.bleeding);
  std::printf("  gap %.2f m, %s: %zu points, %zu bleeding (%.3f..%.3f m), %zu with two echoes\n", gap,
              returnModeName(mode).c_str(), b.points, b.bleeding, b.min_bleed_range, b.max_bleed_range,
              b.two_echo_points);
  return b;
}

}  // namespace

TEST(Bleeding, AppearsBetweenSurfacesCloserThanThePulseResolution) {
  const double resolution = lidarModel("avia").pulseResolutionM();  // c tau / 2 = 0.6 m
  const double gap = 0.2;
  ASSERT_LT(gap, resolution);
  const BleedResult b = bleed(gap, ReturnMode::kStrongest);
  EXPECT_GT(b.bleeding, 20u);
  EXPECT_GT(b.min_bleed_range, 10.0 + 0.02);  // strictly between the surfaces
  EXPECT_LT(b.max_bleed_range, 10.0 + gap - 0.02);
  EXPECT_EQ(b.two_echo_points, 0u);  // merged: never two echoes
}

TEST(Bleeding, AbsentWhenTheSurfacesAreFarApart) {
  const double gap = 3.0;  // five times the pulse resolution
  for (ReturnMode mode : {ReturnMode::kStrongest, ReturnMode::kDual}) {
    const BleedResult b = bleed(gap, mode);
    EXPECT_EQ(b.bleeding, 0u) << returnModeName(mode);
    EXPECT_GT(b.two_echo_points, 20u) << returnModeName(mode);  // the edge pulses see both surfaces
  }
}

namespace {

LidarSimResult planeRun(const RayCaster& caster, int threads, std::uint64_t seed, double settle_tolerance = 0.0) {
  tbb::global_control limit(tbb::global_control::max_allowed_parallelism, static_cast<std::size_t>(threads));
  const LidarModel& m = lidarModel("avia");
  const auto pattern = ScanPattern::create(m);
  LidarSimOptions o;
  o.integration_time_s = 0.05;  // 12,000 pulses
  o.seed = seed;
  o.pulses_per_task = 512;
  o.edge_settle_tolerance = settle_tolerance;
  if (settle_tolerance > 0.0) o.edge_refinement = EdgeRefinement::kFull;  // settling orders the whole set
  return simulateLidar(caster, m, *pattern, Isometry3d::Identity(), o);
}

}  // namespace

TEST(Plane, MeanRangeErrorWithinNoiseAndSpreadAsConfigured) {
  AnalyticCaster caster;
  caster.rects = {wall(15.0, 0.5f, 7)};
  const LidarSimResult r = planeRun(caster, 2, 11);
  ASSERT_EQ(r.pulses, 12000u);
  ASSERT_EQ(r.cloud.size(), 12000u);  // one point per pulse: every pulse hits the plane
  EXPECT_EQ(r.label_counts[kLabelTrue], 12000u);
  const double* xs = col(r.cloud, "xs");
  const double* x0 = col(r.cloud, "x0");
  const double* object = col(r.cloud, "object");
  double sum = 0, sum2 = 0, max_clean = 0;
  for (std::size_t i = 0; i < r.cloud.size(); ++i) {
    const Eigen::Vector3f& p = r.cloud.points[i];
    const double true_range = 15.0 / (p.x() / p.norm());  // along the central ray
    const double e = p.norm() - true_range;
    sum += e;
    sum2 += e * e;
    const Eigen::Vector3d p0(x0[i], col(r.cloud, "y0")[i], col(r.cloud, "z0")[i]);
    max_clean = std::max(max_clean, std::abs(p0.norm() - true_range));
    EXPECT_NEAR(xs[i], 15.0, 1e-4);
    EXPECT_EQ(object[i], 7.0);
  }
  const double n = static_cast<double>(r.cloud.size());
  const double mean = sum / n, sd = std::sqrt(sum2 / n - mean * mean);
  std::printf("  plane at 15 m: mean range error %.2e m, spread %.4f m, worst noise-free error %.2e m\n", mean, sd,
              max_clean);
  EXPECT_LT(std::abs(mean), 4.0 * 0.02 / std::sqrt(n));
  EXPECT_NEAR(sd, 0.02, 0.03 * 0.02);
  EXPECT_LT(max_clean, 2e-3);  // the echo peak sits on the surface (footprint spread is symmetric)
  // Reflectivity byte of a 50% diffuse plane: 150 x 0.5 x cos(incidence).
  const double* t = col(r.cloud, "time");
  for (std::size_t i = 0; i < r.cloud.size(); ++i) {
    const double cos_i = r.cloud.points[i].x() / r.cloud.points[i].norm();
    EXPECT_NEAR(r.cloud.intensity[i], 75.0 * cos_i, 1.01);
    if (i > 0) {
      EXPECT_GE(t[i], t[i - 1]);
    }
  }
}

namespace {

/// The same labels, points, intensities and every field, bit for bit (NaN matching NaN).
void expectIdenticalClouds(const LidarSimResult& a, const LidarSimResult& b) {
  EXPECT_EQ(a.label_counts, b.label_counts);
  ASSERT_EQ(a.cloud.size(), b.cloud.size());
  for (std::size_t i = 0; i < a.cloud.size(); ++i) {
    ASSERT_EQ(a.cloud.points[i], b.cloud.points[i]) << i;
    ASSERT_EQ(a.cloud.intensity[i], b.cloud.intensity[i]) << i;
  }
  for (std::size_t f = 0; f < a.cloud.fields.size(); ++f) {
    const auto& va = a.cloud.fields[f].values;
    const auto& vb = b.cloud.fields[f].values;
    for (std::size_t i = 0; i < va.size(); ++i)
      if (!(std::isnan(va[i]) && std::isnan(vb[i]))) {
        ASSERT_EQ(va[i], vb[i]) << a.cloud.fields[f].name << " " << i;
      }
  }
}

}  // namespace

TEST(Determinism, OneAndTwoThreadsGiveTheIdenticalCloud) {
  AnalyticCaster caster;
  caster.rects = {wall(6.0, 0.9f, 1, -1, true), wall(6.3, 0.2f, 2), wall(4.0, 0.6f, 3, 1, false)};
  // With the settling refinement on: a refined pulse's stopping point depends on (seed, pulse) only.
  const LidarSimResult a = planeRun(caster, 1, 5, 0.03), b = planeRun(caster, 2, 5, 0.03), c = planeRun(caster, 2, 6, 0.03);
  ASSERT_EQ(a.cloud.size(), b.cloud.size());
  ASSERT_GT(a.label_counts[kLabelBleeding] + a.label_counts[kLabelInflation], 0u);
  ASSERT_GT(a.pulses_refined_settled, 0u);  // refined pulses stop when settled, alike on any thread count
  expectIdenticalClouds(a, b);
  // Another seed: other noise.
  std::size_t differ = 0;
  for (std::size_t i = 0; i < std::min(a.cloud.size(), c.cloud.size()); ++i) differ += a.cloud.points[i] != c.cloud.points[i];
  EXPECT_GT(differ, a.cloud.size() / 2);
  // Local refinement (the default), every field: its cells and stand-ins depend on the pulse alone.
  const LidarSimResult la = planeRun(caster, 1, 5), lb = planeRun(caster, 2, 5);
  ASSERT_GT(la.edge_rays_traced, 0u);
  EXPECT_EQ(la.edge_rays_traced, lb.edge_rays_traced);
  expectIdenticalClouds(la, lb);
}

TEST(EmbreeScene, AgreesWithTheAnalyticPlane) {
  using mfcalib::test::GltfBuilder;
  const auto dir = mfcalib::test::testDir("lidar_plane");
  GltfBuilder g;
  tinygltf::Value::Object extras;
  extras["lidar_reflectivity"] = tinygltf::Value(0.5);
  const int mat = g.addMaterial(Eigen::Vector4d(0.5, 0.5, 0.5, 1.0), -1, extras);
  g.addNode("wall", g.addMesh(mfcalib::test::quadMesh({15.0f, -50.0f, -50.0f}, {0, 100.0f, 0}, {0, 0, 100.0f}, mat)));
  Isometry3d T_world_camera = Isometry3d::Identity();
  T_world_camera.linear() << 0, 0, 1, -1, 0, 0, 0, -1, 0;  // camera looks along x
  g.addRig(Isometry3d::Identity(), T_world_camera);
  g.write(dir / "plane.glb");
  const Scene scene = Scene::load(dir / "plane.glb");
  const SceneRayCaster embree(scene);
  AnalyticCaster analytic;
  analytic.rects = {wall(15.0, 0.5f, 1)};
  const LidarSimResult a = planeRun(embree, 2, 3), b = planeRun(analytic, 2, 3);
  ASSERT_EQ(a.cloud.size(), b.cloud.size());
  EXPECT_EQ(a.label_counts[kLabelTrue], a.cloud.size());
  for (std::size_t i = 0; i < a.cloud.size(); ++i)
    ASSERT_LT((a.cloud.points[i] - b.cloud.points[i]).norm(), 1e-3) << i;
  std::filesystem::remove_all(dir);
}
