// The beam-bias study's measurement (validate/beam_study.hpp) on analytic edges: the simulator's
// inflation points beyond a plate's edge, whose exact offsets follow from the plate's position, must
// be measured as they are, on wide plates and on bars thinner than the inflation band (a lamp's arm),
// and the calibrator's echo model must predict them (issue 6: within 20 %; here within 10 %).
#include <gtest/gtest.h>

#include <cmath>
#include <algorithm>
#include <random>

#include "mfcalib/core/error.hpp"
#include "mfcalib/core/lidar_model.hpp"
#include "mfcalib/sim/lidar_sim.hpp"
#include "mfcalib/sim/scan_pattern.hpp"
#include "sim/analytic_caster.hpp"
#include "validate/beam_study.hpp"
#include "validate/beam_surfaces.hpp"

using namespace mfcalib;
using namespace mfcalib::test;

namespace {

// A plate facing the LiDAR at distance d: 40 m wide and `height` tall with its top edge at z = 0
// (a horizontal edge, across the beam's wide axis), or, `vertical` set, 40 m tall and wide with its
// left edge at y = 0 (a vertical edge, across the narrow axis).
Rect plate(double d, double height, bool vertical = false) {
  Rect r;
  r.center = vertical ? Eigen::Vector3d(d, -20.0, 0.0) : Eigen::Vector3d(d, 0.0, -height / 2);
  r.u = Eigen::Vector3d::UnitY();
  r.v = Eigen::Vector3d::UnitZ();
  r.half_u = 20.0;
  r.half_v = vertical ? 20.0 : height / 2;
  r.reflectivity = 0.3f;
  return r;
}

struct StudyRun {
  validate::BeamStudyResult study;
  double exact_mean_rad = 0;  ///< mean angular offset of the inflation points beyond the nearer edge
  int inflation = 0;
};

// Simulates 1.5 s of Avia scanning and measures the inflation. `edge_offset(u)` gives the exact
// angular distance of direction u beyond the plate (from the plate's geometry).
template <typename EdgeOffset>
StudyRun run(const AnalyticCaster& caster, EdgeOffset edge_offset) {
  const LidarModel& m = lidarModel("avia");
  const auto pattern = sim::ScanPattern::create(m);
  sim::LidarSimOptions o;
  o.integration_time_s = 1.5;
  const sim::LidarSimResult sim = sim::simulateLidar(caster, m, *pattern, Isometry3d::Identity(), o);
  StudyRun r;
  const auto* label = sim.cloud.field("label");
  const auto *x0 = sim.cloud.field("x0"), *y0 = sim.cloud.field("y0"), *z0 = sim.cloud.field("z0");
  double sum = 0;
  for (std::size_t i = 0; i < sim.cloud.size(); ++i) {
    if (label->values[i] != sim::kLabelInflation) continue;
    sum += edge_offset(Eigen::Vector3d(x0->values[i], y0->values[i], z0->values[i]));
    ++r.inflation;
  }
  r.exact_mean_rad = r.inflation > 0 ? sum / r.inflation : 0.0;
  calib::BeamCorrectionOptions prediction;
  prediction.beam = m.beam;
  // As the validation's beam section does: the points weighted by the rosette's own pulse density
  // (1.5 s of it is too sparse for a density in the narrow window: the bins stay unweighted).
  const validate::PulseDensity density(*pattern, 0, pattern->pulseCount(o.integration_time_s));
  r.study = validate::measureInflation(sim.cloud, caster, Isometry3d::Identity(), m.beam, prediction, {}, &density);
  return r;
}

double measuredMeanRad(const validate::BeamStudyResult& s) {
  double sum = 0;
  for (const auto& x : s.samples) sum += x.measured_m / x.range_m;
  return s.samples.empty() ? 0.0 : sum / static_cast<double>(s.samples.size());
}

void expectMeasuredAndPredicted(const StudyRun& r, const std::string& what) {
  ASSERT_GT(r.inflation, 500) << what;
  // Nearly every inflation point is measured, at its exact offset.
  EXPECT_GT(r.study.measured_points, 0.95 * r.inflation) << what;
  EXPECT_NEAR(measuredMeanRad(r.study), r.exact_mean_rad, 0.02 * r.exact_mean_rad) << what;
  int compared = 0;
  for (const auto& b : r.study.bins) {
    if (b.points < 100) continue;
    ++compared;
    EXPECT_NEAR(b.ratio(), 1.0, 0.10) << what << ": bin " << b.range_lo_m << "-" << b.range_hi_m << " m, "
                                      << b.angle_lo_deg << "-" << b.angle_hi_deg << " deg";
    // Offsets spread evenly over the band: the standard error of twice their mean is e / sqrt(3 n).
    const double uniform_se = b.measured_m / std::sqrt(3.0 * b.points);
    EXPECT_NEAR(b.measured_se_m, uniform_se, 0.25 * uniform_se) << what;
    EXPECT_NEAR(b.ratioSe(), b.ratio() * uniform_se / b.measured_m, 0.25 * b.ratio() * uniform_se / b.measured_m) << what;
  }
  EXPECT_GT(compared, 0) << what;
}

}  // namespace

TEST(BeamStudy, MeasuresTheInflationAboveWidePlatesAndThinBars) {
  // Against the sky the band is set by the footprint alone (about 2.3 sigma wide), so a bar 6 cm
  // tall at 19 m (1.5 sigma) is inflated as far as a wall's top; before the march in edgeDistance
  // the study measured such bars at 0.4-0.7 of their true band.
  for (const double d : {10.0, 19.0})
    for (const double height : {100.0, 0.06}) {
      AnalyticCaster caster;
      caster.rects.push_back(plate(d, height));
      // Angular distance to an edge = asin of the ray's component along the normal of the plane
      // through the LiDAR and the edge: z for the top edge, (height, 0, d) for the bottom one.
      const Eigen::Vector3d bottom = Eigen::Vector3d(height, 0.0, d).normalized();
      const StudyRun r = run(caster, [&](const Eigen::Vector3d& p) {
        const Eigen::Vector3d u = p.normalized();
        return u.z() > 0 ? std::asin(u.z()) : std::asin(std::abs(u.dot(bottom)));
      });
      expectMeasuredAndPredicted(r, "plate " + std::to_string(height) + " m tall at " + std::to_string(d) + " m");
    }
}

TEST(BeamStudy, MeasuresTheNarrowAxisAtAVerticalEdge) {
  AnalyticCaster caster;
  caster.rects.push_back(plate(8.0, 0.0, true));
  const StudyRun r = run(caster, [](const Eigen::Vector3d& p) { return std::asin(p.normalized().y()); });
  expectMeasuredAndPredicted(r, "vertical edge at 8 m");
  for (const auto& s : r.study.samples) EXPECT_GT(s.angle_from_vertical_deg, 60.0);
}

TEST(BeamStudy, MeasuresAnObliqueBarInFrontOfADarkWall) {
  // A bright bar 2.5 cm wide at 6 m, its edges 47 deg from vertical (outward 43 deg), before a dark wall at 8.4 m
  // (a tripod's leg in the lab): the strongest return decides where the foreground ends.
  const double a = 47.0 * M_PI / 180.0, half = 0.0125;
  AnalyticCaster caster;
  Rect bar;
  bar.center = {6.0, 0.0, 0.0};
  bar.v = Eigen::Vector3d(0, std::sin(a), std::cos(a));
  bar.u = Eigen::Vector3d(0, std::cos(a), -std::sin(a));
  bar.half_v = 20;
  bar.half_u = half;
  bar.reflectivity = 0.5f;
  caster.rects.push_back(bar);
  Rect wall = plate(8.4, 200.0);
  wall.center.z() = 0.0;
  wall.reflectivity = 0.08f;
  wall.object_id = 2;
  caster.rects.push_back(wall);
  // The planes through the LiDAR and each edge of the bar.
  const Eigen::Vector3d n1 = (bar.center + half * bar.u).cross(bar.v).normalized();
  const Eigen::Vector3d n2 = (bar.center - half * bar.u).cross(bar.v).normalized();
  const StudyRun r = run(caster, [&](const Eigen::Vector3d& p) {
    const Eigen::Vector3d u = p.normalized();
    return std::min(std::asin(std::abs(u.dot(n1))), std::asin(std::abs(u.dot(n2))));
  });
  expectMeasuredAndPredicted(r, "oblique bar before a wall");
  for (const auto& s : r.study.samples) {
    // The outward direction is the nearer edge plane's normal; its angle from the footprint's
    // vertical axis (z made perpendicular to the ray) is 43 deg on the axis, less off it.
    const Eigen::Vector3d u = s.point.normalized();
    const Eigen::Vector3d n = std::abs(u.dot(n1)) < std::abs(u.dot(n2)) ? n1 : n2;
    const Eigen::Vector3d v = (Eigen::Vector3d::UnitZ() - u.z() * u).normalized();
    const double expected = std::atan2(std::abs(n.dot(u.cross(v))), std::abs(n.dot(v))) * 180.0 / M_PI;
    EXPECT_NEAR(s.angle_from_vertical_deg, expected, 0.5);
    EXPECT_NEAR(s.surfaces.bg_range, 8.4 * s.point.norm() / s.point.x(), 0.05);  // the wall along that ray
  }
}

TEST(BeamStudy, RefusesACloudWithoutTheSimulatorsFields) {
  PointCloud cloud;
  cloud.points.emplace_back(1.0f, 0.0f, 0.0f);
  AnalyticCaster caster;
  EXPECT_THROW(validate::measureInflation(cloud, caster, Isometry3d::Identity(), lidarModel("avia").beam, {}, {}),
               Error);
}

TEST(BeamStudy, FootprintSurfacesTakeTheStrongestBackgroundEchoAndCountTheSky) {
  // A plate's top edge at 5 m (z = 0). Behind it, above the edge, two walls meet in the direction
  // 1 horizontal footprint sigma left of the ray: a dark one at 12 m on the left (a Gaussian share
  // 1 - Phi(1) = 0.159 of the background part of the footprint) and a bright one at 30 m on the
  // right (share 0.841). The split lies between two columns of the sampling grid (midpoints of
  // half-sigma cells), not on one.
  const BeamModel beam = lidarModel("avia").beam;
  const double split = std::tan(1.0 * beam.sigmaHorizontalRad()), share_right = 0.5 * std::erfc(-1.0 / std::sqrt(2.0));
  auto wall = [](double d, double y_lo, double y_hi, float rho, std::uint32_t id) {
    Rect r = plate(d, 100.0);
    r.center = {d, 0.5 * (y_lo + y_hi), 50.0};
    r.half_u = 0.5 * (y_hi - y_lo);
    r.half_v = 50.0;
    r.reflectivity = rho;
    r.object_id = id;
    return r;
  };
  AnalyticCaster caster;
  caster.rects.push_back(plate(5.0, 100.0));
  caster.rects.push_back(wall(12.0, 12.0 * split, 40.0, 0.2f, 2));
  caster.rects.push_back(wall(30.0, -40.0, 30.0 * split, 0.9f, 3));
  const validate::FootprintSamplingOptions o;
  calib::EdgeSurfaces s;
  double fg_range = 0;
  const auto surfaces = [&](const Eigen::Vector3d& dir) {
    return validate::footprintSurfaces(caster, Isometry3d::Identity(), dir.normalized(), 1, beam, o, &s, &fg_range);
  };
  ASSERT_TRUE(surfaces(Eigen::Vector3d::UnitX()));
  EXPECT_NEAR(fg_range, 5.0, 1e-3);
  EXPECT_NEAR(s.fg_reflectivity, 0.3, 0.005);
  EXPECT_FALSE(s.bg_absent);
  // Echoes per unit of footprint: 0.9 x 0.841 / 900 on the right beats 0.2 x 0.159 / 144.
  EXPECT_NEAR(s.bg_range, 30.0, 0.01);
  EXPECT_NEAR(s.bg_reflectivity, 0.9 * share_right, 0.01);
  // Sky on the right instead: the left wall's echo, on its share only.
  caster.rects.pop_back();
  ASSERT_TRUE(surfaces(Eigen::Vector3d::UnitX()));
  EXPECT_NEAR(s.bg_range, 12.0, 0.01);
  EXPECT_NEAR(s.bg_reflectivity, 0.2 * (1.0 - share_right), 0.003);
  // Sky everywhere behind: no background.
  caster.rects.pop_back();
  ASSERT_TRUE(surfaces(Eigen::Vector3d::UnitX()));
  EXPECT_TRUE(s.bg_absent);
  // Far above the edge no sub-ray reaches the plate: no surfaces.
  EXPECT_FALSE(surfaces(Eigen::Vector3d(1.0, 0.0, 0.2)));
}

TEST(BeamStudy, PredictsAtTheEndOfTheInflationBehindAGrazingLid) {
  // A crate at 18 m seen from 0.86 m above its lid (the open scene's): a bright front face and, above
  // it, the lid at grazing incidence (cos 0.046), 1.2 footprint sigmas tall in the scan; the
  // silhouette is the lid's far edge, with sky behind. The last pulses that still report the crate
  // see only the dim lid: a footprint centred on the edge averages in the front face and predicts
  // far beyond the end; centred where the inflation ends it comes within the 20% (the printed line:
  // measured 54.2 mm, 60.1 predicted, 91.5 centred on the edge, at 2567370; at 7ad19cd, before the
  // clipped, edge-refined beam, 49.7 / 61.9 / 82.4, within 30% only).
  AnalyticCaster caster;
  caster.rects = grazingLidCrate();
  const Eigen::Vector3d up = Eigen::Vector3d(0.86, 0.0, 19.0).normalized();  // normal of the LiDAR-edge plane
  const StudyRun r = run(caster, [&](const Eigen::Vector3d& p) { return std::asin(p.normalized().dot(up)); });
  ASSERT_GT(r.inflation, 300);
  EXPECT_GT(r.study.measured_points, 0.95 * r.inflation);
  EXPECT_NEAR(measuredMeanRad(r.study), r.exact_mean_rad, 0.02 * r.exact_mean_rad);
  int compared = 0;
  for (const auto& b : r.study.bins) {
    if (b.points < 100) continue;
    ++compared;
    EXPECT_NEAR(b.ratio(), 1.0, 0.20) << "bin " << b.range_lo_m << "-" << b.range_hi_m << " m";
  }
  EXPECT_GT(compared, 0);
  // Centred on the edge alone, the prediction is off by more than twice as much.
  const BeamModel beam = lidarModel("avia").beam;
  const Eigen::Vector3d edge = Eigen::Vector3d(19.0, 0.0, -0.86).normalized();
  calib::EdgeSurfaces s;
  double fg_range = 0.0;
  ASSERT_TRUE(validate::footprintSurfaces(caster, Isometry3d::Identity(), edge, 1, beam, {}, &s, &fg_range));
  calib::BeamCorrectionOptions prediction;
  const double at_edge = calib::predictedInflation(fg_range, up, edge, beam, prediction, s);
  const double measured = 2.0 * r.exact_mean_rad * fg_range;
  std::printf("lid: measured %.1f mm, predicted %.1f mm at the inflation's end, %.1f mm centred on the edge\n",
              1000 * measured, 1000 * r.study.bins.front().predicted_m, 1000 * at_edge);
  EXPECT_GT(at_edge - measured, 2.0 * std::abs(r.study.bins.front().predicted_m - measured));
}

namespace {

/// Pulses uniformly at random over azimuth [-1, 1] deg and elevation [-0.5, 0.6] deg, plus as many
/// again over elevation [0, dense_to_deg) when that is positive: twice the density there.
std::vector<Eigen::Vector3d> randomPulses(int n, double dense_to_deg, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> az(-1.0, 1.0), el(-0.5, 0.6), band(0.0, dense_to_deg > 0 ? dense_to_deg : 1.0);
  const auto dir = [](double a, double e) {
    a *= M_PI / 180.0;
    e *= M_PI / 180.0;
    return Eigen::Vector3d(std::cos(e) * std::cos(a), std::cos(e) * std::sin(a), std::sin(e));
  };
  std::vector<Eigen::Vector3d> d;
  for (int i = 0; i < n; ++i) d.push_back(dir(az(rng), el(rng)));
  if (dense_to_deg > 0) {
    const int extra = static_cast<int>(n * dense_to_deg / 1.1);
    for (int i = 0; i < extra; ++i) d.push_back(dir(az(rng), band(rng)));
  }
  return d;
}

/// The study's single bin over the inflation beyond a plate's top edge at 10 m, before a wall at 20 m.
validate::BeamBin plateBin(const std::vector<Eigen::Vector3d>& dirs, bool weighted) {
  AnalyticCaster caster;
  caster.rects.push_back(plate(10.0, 100.0));
  Rect wall = plate(20.0, 200.0);
  wall.center.z() = 0.0;
  wall.object_id = 2;
  caster.rects.push_back(wall);
  const LidarModel& m = lidarModel("avia");
  const sim::ListPattern pattern(dirs, 1e5);
  sim::LidarSimOptions o;
  o.integration_time_s = 0.0;  // each direction once
  const sim::LidarSimResult sim = sim::simulateLidar(caster, m, pattern, Isometry3d::Identity(), o);
  calib::BeamCorrectionOptions prediction;
  prediction.beam = m.beam;
  const validate::PulseDensity density(pattern, 0, dirs.size());
  const validate::BeamStudyResult r = validate::measureInflation(sim.cloud, caster, Isometry3d::Identity(), m.beam,
                                                                 prediction, {}, weighted ? &density : nullptr);
  EXPECT_EQ(r.bins.size(), 1u);
  return r.bins.empty() ? validate::BeamBin{} : r.bins.front();
}

}  // namespace

TEST(BeamStudy, WeightsThePointsByThePatternsPulseDensity) {
  // Twice as many pulses in the first 0.06 deg (half a footprint sigma) beyond the edge as elsewhere,
  // as in the bands of the Avia's 30 s rosette (pulse_density.hpp): the inflation points crowd near
  // the edge and twice their plain mean falls short of the band. Weighted by the inverse of the
  // pattern's density, the estimate is that of evenly spread pulses.
  const validate::BeamBin even = plateBin(randomPulses(40000, 0.0, 1), false);
  const validate::BeamBin crowded = plateBin(randomPulses(40000, 0.06, 2), false);
  const validate::BeamBin weighted = plateBin(randomPulses(40000, 0.06, 2), true);
  std::printf("plate at 10 m: twice the mean offset %.2f mm (even pulses), %.2f mm (crowded), %.2f mm (crowded, "
              "weighted); predicted %.2f mm\n",
              1000 * even.measured_m, 1000 * crowded.measured_m, 1000 * weighted.measured_m, 1000 * weighted.predicted_m);
  ASSERT_GT(even.points, 1000);
  EXPECT_TRUE(weighted.weighted);  // 18,000 pulses per square degree: every point's density is known
  EXPECT_FALSE(crowded.weighted);
  EXPECT_LT(crowded.measured_m, 0.9 * even.measured_m);  // the premise
  EXPECT_NEAR(weighted.measured_m, even.measured_m, 0.04 * even.measured_m);
  EXPECT_NEAR(weighted.ratio(), even.ratio(), 0.05);
  // The weighted standard error is larger than the plain one, not smaller.
  EXPECT_GT(weighted.measured_se_m, 0.8 * crowded.measured_se_m);
}

TEST(BeamStudy, TheEdgeAlignedFootprintResolvesASliverAtTheSilhouette) {
  // A bright board's top edge at 6 m seen from 0.7 m above it (the beam scene's nearest board): its
  // top face, 2 cm deep, is a sliver about 0.2 footprint sigmas tall in the scan at cos(incidence)
  // 0.11, between the bright front face and the silhouette. Where the inflation ends, the footprint's
  // foreground part is dominated by that sliver. Sampled 0.5 sigma apart (the footprint's own axes)
  // some offsets put a grid row on it and others do not; sampled 0.1 sigma apart across the edge,
  // the foreground's echo varies smoothly with the offset and agrees with a grid 10 times finer.
  AnalyticCaster caster;
  const std::vector<Rect> board = mfcalib::test::boxTopEdge(6.0, 0.02, -0.7, 50.0, 0.9f);
  Rect wall = plate(11.0, 200.0);
  wall.center.z() = 0.0;
  wall.object_id = 2;
  wall.reflectivity = 0.9f;
  caster.rects = {board[0], board[1], wall};
  const BeamModel beam = lidarModel("avia").beam;
  const Eigen::Vector3d edge = Eigen::Vector3d(6.02, 0.0, -0.7).normalized();
  const Eigen::Vector3d up = (Eigen::Vector3d::UnitZ() - edge.z() * edge).normalized();
  validate::FootprintSamplingOptions fine;
  fine.across_half_steps = 300;
  double worst_aligned = 0.0, worst_axes = 0.0;
  for (double x = 0.5; x <= 0.9 + 1e-9; x += 0.05) {
    const Eigen::Vector3d centre = (edge + std::tan(x * beam.sigmaVerticalRad()) * up).normalized();
    calib::EdgeSurfaces axes, aligned, reference;
    double r = 0.0;
    ASSERT_TRUE(validate::footprintSurfaces(caster, Isometry3d::Identity(), centre, 1, beam, {}, &axes, &r));
    ASSERT_TRUE(validate::footprintSurfaces(caster, Isometry3d::Identity(), centre, 1, beam, {}, &aligned, &r, up));
    ASSERT_TRUE(validate::footprintSurfaces(caster, Isometry3d::Identity(), centre, 1, beam, fine, &reference, &r, up));
    worst_aligned = std::max(worst_aligned, std::abs(aligned.fg_reflectivity / reference.fg_reflectivity - 1.0));
    worst_axes = std::max(worst_axes, std::abs(axes.fg_reflectivity / reference.fg_reflectivity - 1.0));
  }
  std::printf("sliver: worst foreground echo error %.3f edge-aligned, %.3f on the footprint's axes\n", worst_aligned,
              worst_axes);
  EXPECT_LT(worst_aligned, 0.05);
  EXPECT_GT(worst_axes, 0.15);  // the premise: what the beam scene's board bin suffered from
}
