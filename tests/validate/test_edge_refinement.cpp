// Edge refinement (lidar_sim.hpp): only pulses whose footprint straddles an edge are traced again
// with edge_sub_rays sub-rays, and each of them is then the finely sampled pulse exactly. Against the
// sky, where only the detection threshold ends a bright foreground, 32 sub-rays stop well short of
// the clipped footprint's edge; refined, the simulator meets the calibrator's model.
#include <gtest/gtest.h>

#include <tbb/global_control.h>

#include <cmath>
#include <cstdio>
#include <optional>
#include <string>

#include "sim/analytic_caster.hpp"
#include "mfcalib/calib/registration/beam_correction.hpp"
#include "mfcalib/core/error.hpp"
#include "mfcalib/core/lidar_model.hpp"
#include "mfcalib/sim/lidar_sim.hpp"
#include "mfcalib/sim/scan_pattern.hpp"

using namespace mfcalib;
using namespace mfcalib::sim;
using mfcalib::test::AnalyticCaster;
using mfcalib::test::wall;

namespace {

/// `per_step` pulses at each of the offsets -from..+to footprint sigmas (steps of `step`) from
/// direction `edge`, moved along the unit `outward` (perpendicular to it).
std::vector<Eigen::Vector3d> sweepAcross(const Eigen::Vector3d& edge, const Eigen::Vector3d& outward, double sigma,
                                         double from, double to, double step, int per_step, std::vector<double>* offsets) {
  std::vector<Eigen::Vector3d> dirs;
  for (double x = -from; x <= to + 1e-9; x += step) {
    offsets->push_back(x);
    for (int k = 0; k < per_step; ++k) dirs.push_back((edge + std::tan(x * sigma) * outward).normalized());
  }
  return dirs;
}

struct SweepResult {
  double expected_inflation_sigmas = 0.0;  ///< integral of P(foreground | x) over x >= 0
  std::uint64_t pulses = 0, refined = 0;
};

SweepResult sweep(const AnalyticCaster& caster, const Eigen::Vector3d& edge, const Eigen::Vector3d& outward, double from,
                  double to, double step, int per_step, int sub_rays, int edge_sub_rays,
                  double edge_rim_share = LidarSimOptions{}.edge_rim_share,
                  EdgeRefinement refinement = LidarSimOptions{}.edge_refinement) {
  const LidarModel& m = lidarModel("avia");
  const double sigma = m.beam.sigmaVerticalRad();
  std::vector<double> offsets;
  const ListPattern pattern(sweepAcross(edge, outward, sigma, from, to, step, per_step, &offsets), 1e5);
  LidarSimOptions o;
  o.integration_time_s = 0.0;  // each direction once
  o.range_sigma_m = 0.0;
  o.sub_rays = sub_rays;
  o.edge_sub_rays = edge_sub_rays;
  o.edge_rim_share = edge_rim_share;
  o.edge_refinement = refinement;
  const LidarSimResult r = simulateLidar(caster, m, pattern, Isometry3d::Identity(), o);
  std::vector<int> fg(offsets.size(), 0);
  const auto* object = r.cloud.field("object");
  const auto* time = r.cloud.field("time");
  for (std::size_t i = 0; i < r.cloud.size(); ++i) {
    const auto pulse = static_cast<std::size_t>(std::llround(time->values[i] * 1e5));
    if (object->values[i] == 1.0) ++fg[pulse / static_cast<std::size_t>(per_step)];
  }
  SweepResult s;
  s.pulses = r.pulses;
  s.refined = r.pulses_refined;
  for (std::size_t k = 0; k + 1 < offsets.size(); ++k)
    if (offsets[k] >= -1e-9)
      s.expected_inflation_sigmas += 0.5 * (fg[k] + fg[k + 1]) / per_step * step;
  return s;
}

}  // namespace

TEST(EdgeRefinement, OnlyPulsesAcrossAnEdgeAreTracedAgain) {
  // A board below the x axis at 10 m before a wall at 20 m: a horizontal edge, the footprint's wide
  // (vertical) axis across it. Pulses from -6 to +6 sigma.
  AnalyticCaster caster;
  caster.rects = {wall(10.0, 0.5f, 1, -1, true), wall(20.0, 0.5f, 2)};
  const Eigen::Vector3d edge = Eigen::Vector3d::UnitX(), up = Eigen::Vector3d::UnitZ();
  const SweepResult r = sweep(caster, edge, up, 6.0, 6.0, 0.05, 20, 32, 256);
  // Every pulse within 3 sigma of the edge has a sub-ray or a probe ray (on the footprint's rim, 3
  // sigma) on each side: a half of the sweep; none beyond 3 sigma has.
  EXPECT_GE(r.refined, r.pulses * 45 / 100);
  EXPECT_LE(r.refined, r.pulses * 3.6 / 6);
  // Wholly on one wall: nothing to refine. Off (edge_sub_rays <= sub_rays): nothing refined.
  AnalyticCaster plain;
  plain.rects = {wall(20.0, 0.5f, 2)};
  EXPECT_EQ(sweep(plain, edge, up, 6.0, 6.0, 0.05, 20, 32, 256).refined, 0u);
  EXPECT_EQ(sweep(caster, edge, up, 6.0, 6.0, 0.05, 20, 32, 32).refined, 0u);
  EXPECT_EQ(sweep(caster, edge, up, 6.0, 6.0, 0.05, 20, 32, 0).refined, 0u);
}

TEST(EdgeRefinement, AGrazingLidsPulsesAreTheFinelySampledOnes) {
  // The open scene's crate (test_beam_study.cpp): a bright front face at 18 m and above it a lid
  // seen at grazing incidence, whose far edge is the silhouette, sky behind.
  AnalyticCaster caster;
  caster.rects = mfcalib::test::grazingLidCrate();
  const Eigen::Vector3d edge = Eigen::Vector3d(19.0, 0.0, -0.86).normalized();
  const Eigen::Vector3d up = (Eigen::Vector3d::UnitZ() - edge.z() * edge).normalized();
  const int per_step = 200;
  const SweepResult coarse = sweep(caster, edge, up, 1.0, 4.0, 0.1, per_step, 32, 0);
  const double rim = LidarSimOptions{}.edge_rim_share;
  const SweepResult refined = sweep(caster, edge, up, 1.0, 4.0, 0.1, per_step, 32, 256, rim, EdgeRefinement::kFull);
  const SweepResult local = sweep(caster, edge, up, 1.0, 4.0, 0.1, per_step, 32, 256, rim, EdgeRefinement::kLocal);
  const SweepResult refined_equal = sweep(caster, edge, up, 1.0, 4.0, 0.1, per_step, 32, 256, 0.0, EdgeRefinement::kFull);
  const SweepResult everywhere = sweep(caster, edge, up, 1.0, 4.0, 0.1, per_step, 256, 0);
  const SweepResult fine = sweep(caster, edge, up, 1.0, 4.0, 0.1, per_step, 512, 0);
  std::printf("grazing lid: E[e] %.3f sigma at 32 sub-rays, %.3f refined to 256 at the edge (%.3f locally, %.3f "
              "with equal sub-rays), %.3f at 256 and %.3f at 512 on every pulse\n",
              coarse.expected_inflation_sigmas, refined.expected_inflation_sigmas, local.expected_inflation_sigmas,
              refined_equal.expected_inflation_sigmas, everywhere.expected_inflation_sigmas,
              fine.expected_inflation_sigmas);
  // Every pulse that reports the lid straddles its silhouette (the probe rays lie on the footprint's
  // rim): refined with equal sub-rays, it is the 256-sub-ray pulse exactly (same sampler, same rotation).
  EXPECT_GT(refined.refined, refined.pulses * 8 / 10);
  EXPECT_NEAR(refined_equal.expected_inflation_sigmas, everywhere.expected_inflation_sigmas, 1e-9);
  // The finer samplings agree, the rim-weighted refinement too, whole or local (the printed line).
  EXPECT_NEAR(refined.expected_inflation_sigmas, fine.expected_inflation_sigmas, 0.05 * fine.expected_inflation_sigmas);
  EXPECT_NEAR(local.expected_inflation_sigmas, fine.expected_inflation_sigmas, 0.05 * fine.expected_inflation_sigmas);
}

TEST(EdgeRefinement, ABrightPlateAgainstTheSkyReachesTheModelsInflation) {
  // A plate below the x axis, nothing behind: it is reported as long as its echo clears the detection
  // threshold. A grey one at 15 m (open's poles against the sky) down to 0.13% of the footprint; a
  // white one at 10 m down to 0.006%, near the clip, where 256 equal sub-rays thin out: the
  // refinement puts half of them on the rim.
  struct Case {
    double range;
    float reflectivity;
  };
  for (const Case& c : {Case{15.0, 0.5f}, Case{10.0, 0.9f}}) {
    AnalyticCaster caster;
    caster.rects = {wall(c.range, c.reflectivity, 1, -1, true)};
    const Eigen::Vector3d edge = Eigen::Vector3d::UnitX(), up = Eigen::Vector3d::UnitZ();
    const SweepResult coarse = sweep(caster, edge, up, 1.0, 4.0, 0.05, 200, 32, 0);
    const double rim = LidarSimOptions{}.edge_rim_share;
    const SweepResult refined = sweep(caster, edge, up, 1.0, 4.0, 0.05, 200, 32, 256, rim, EdgeRefinement::kFull);
    const SweepResult local = sweep(caster, edge, up, 1.0, 4.0, 0.05, 200, 32, 256, rim, EdgeRefinement::kLocal);
    const SweepResult refined_equal = sweep(caster, edge, up, 1.0, 4.0, 0.05, 200, 32, 256, 0.0, EdgeRefinement::kFull);
    const SweepResult fine = sweep(caster, edge, up, 1.0, 4.0, 0.05, 200, 1024, 0);
    calib::EdgeSurfaces s;
    s.fg_reflectivity = c.reflectivity;
    s.bg_absent = true;
    const LidarModel& m = lidarModel("avia");
    const double sigma_m = c.range * std::tan(m.beam.sigmaVerticalRad());
    const double model =
        calib::predictedInflation(c.range, up, edge, m.beam, calib::BeamCorrectionOptions{}, s) / sigma_m;
    std::printf("sky-backed plate %.1f at %.0f m: E[e] %.3f sigma at 32 sub-rays, %.3f refined to 256 (%.3f locally, "
                "%.3f with equal sub-rays), %.3f at 1024; model %.3f\n",
                c.reflectivity, c.range, coarse.expected_inflation_sigmas, refined.expected_inflation_sigmas,
                local.expected_inflation_sigmas, refined_equal.expected_inflation_sigmas, fine.expected_inflation_sigmas,
                model);
    // 32 equal sub-rays end the plate where the last of them leaves it, well inside the clip.
    EXPECT_LT(coarse.expected_inflation_sigmas, 0.85 * fine.expected_inflation_sigmas);
    EXPECT_NEAR(refined.expected_inflation_sigmas, fine.expected_inflation_sigmas,
                0.02 * fine.expected_inflation_sigmas);
    // Local refinement, held to the same bar.
    EXPECT_NEAR(local.expected_inflation_sigmas, fine.expected_inflation_sigmas, 0.02 * fine.expected_inflation_sigmas);
    EXPECT_NEAR(model, refined.expected_inflation_sigmas, 0.04 * refined.expected_inflation_sigmas);
    EXPECT_LT(model, m.beam.tail_sigmas);
  }
}

namespace {

/// 0.25 s of the Avia's own pattern (60,000 pulses) with the given settling tolerance.
LidarSimResult scan(const AnalyticCaster& caster, double settle_tolerance,
                    EdgeRefinement refinement = EdgeRefinement::kFull, int threads = 0) {
  const LidarModel& m = lidarModel("avia");
  const auto pattern = ScanPattern::create(m);
  LidarSimOptions o;
  o.integration_time_s = 0.25;
  o.edge_settle_tolerance = settle_tolerance;
  o.edge_refinement = refinement;
  std::optional<tbb::global_control> limit;
  if (threads > 0) limit.emplace(tbb::global_control::max_allowed_parallelism, static_cast<std::size_t>(threads));
  o.pulses_per_task = 512;
  return simulateLidar(caster, m, *pattern, Isometry3d::Identity(), o);
}

/// "true inflation bleeding erosion" counts, for the printed lines.
std::string labelText(const LidarSimResult& r) {
  char buf[96];
  std::snprintf(buf, sizeof buf, "%llu %llu %llu %llu", static_cast<unsigned long long>(r.label_counts[0]),
                static_cast<unsigned long long>(r.label_counts[1]), static_cast<unsigned long long>(r.label_counts[2]),
                static_cast<unsigned long long>(r.label_counts[3]));
  return buf;
}

/// Point by point against the full refinement's cloud (one point per pulse).
struct CloudDiff {
  std::size_t identical = 0, same_object = 0;  ///< same position and intensity; same object
  double worst = 0.0, sum = 0.0;               ///< point displacement, metres
};
CloudDiff compareClouds(const LidarSimResult& full, const LidarSimResult& other) {
  CloudDiff c;
  const auto* obj_o = other.cloud.field("object");
  const auto* obj_f = full.cloud.field("object");
  for (std::size_t i = 0; i < full.cloud.size(); ++i) {
    const double d = (other.cloud.points[i] - full.cloud.points[i]).norm();
    c.identical += d == 0.0 && other.cloud.intensity[i] == full.cloud.intensity[i];
    c.same_object += obj_o->values[i] == obj_f->values[i];
    c.worst = std::max(c.worst, d);
    c.sum += d;
  }
  return c;
}

/// `other` keeps the full refinement's echoes: at most `changed` points differ, all but 2 % of the
/// refined pulses name the same object, the points move 1 mm on average and 10 cm at most, and each
/// label's count stays within 5 % (and 5).
void expectCloseToFull(const LidarSimResult& full, const LidarSimResult& other, const CloudDiff& d,
                       std::uint64_t changed) {
  EXPECT_GE(d.identical, full.cloud.size() - changed);
  EXPECT_GE(d.same_object, full.cloud.size() - full.pulses_refined / 50);
  EXPECT_LT(d.sum / full.cloud.size(), 1e-3);
  EXPECT_LT(d.worst, 0.1);
  for (int l = 0; l < 4; ++l)
    EXPECT_NEAR(static_cast<double>(other.label_counts[l]), static_cast<double>(full.label_counts[l]),
                5.0 + 0.05 * static_cast<double>(full.label_counts[l]))
        << pointLabelName(l);
}

}  // namespace

TEST(EdgeRefinement, SettledPulsesStopEarlyAndTheOthersAreTheFullRefinement) {
  // A bright board before a dark wall 0.3 m behind it (bleeding) and a grey panel at 4 m (inflation).
  AnalyticCaster caster;
  caster.rects = {wall(6.0, 0.9f, 1, -1, true), wall(6.3, 0.2f, 2), wall(4.0, 0.6f, 3, 1, false)};
  const LidarSimResult full = scan(caster, 0.0);
  const LidarSimResult adaptive = scan(caster, 0.03);
  // Off: every refined pulse traces all 256 (central ray, 32 sub-rays and 8 probes first).
  ASSERT_GT(full.pulses_refined, full.pulses / 100);
  EXPECT_EQ(full.pulses_refined_settled, 0u);
  EXPECT_EQ(full.edge_rays_traced, full.pulses_refined * 256);
  EXPECT_EQ(full.rays_traced, full.pulses * 41 + full.edge_rays_traced);
  // On: the same pulses refined, most of them settled after 64 or 128 sub-rays.
  EXPECT_EQ(adaptive.pulses_refined, full.pulses_refined);
  EXPECT_GT(adaptive.pulses_refined_settled, adaptive.pulses_refined / 2);
  EXPECT_LT(adaptive.rays_traced, full.rays_traced - adaptive.pulses_refined_settled * 128);
  EXPECT_GE(adaptive.rays_traced, full.rays_traced - adaptive.pulses_refined_settled * 192);
  EXPECT_EQ(adaptive.rays_traced, adaptive.pulses * 41 + adaptive.edge_rays_traced);
  // Pulse by pulse (one point each: strongest return, every pulse hits a surface): the pulses that
  // did not settle are the full refinement's bit for bit; the settled ones report the same surface
  // at nearly the same range.
  ASSERT_EQ(adaptive.cloud.size(), full.pulses);
  ASSERT_EQ(full.cloud.size(), full.pulses);
  const auto [identical, same_object, worst, sum] = compareClouds(full, adaptive);
  std::printf("settling: %llu of %llu refined pulses settled early, rays %llu -> %llu; %zu of %zu points identical, "
              "%zu the same object, range change mean %.2f mm, worst %.1f mm; labels (true, inflation, bleeding, "
              "erosion) %s -> %s\n",
              static_cast<unsigned long long>(adaptive.pulses_refined_settled),
              static_cast<unsigned long long>(adaptive.pulses_refined),
              static_cast<unsigned long long>(full.rays_traced), static_cast<unsigned long long>(adaptive.rays_traced),
              identical, full.cloud.size(), same_object, 1e3 * sum / full.cloud.size(), 1e3 * worst,
              labelText(full).c_str(), labelText(adaptive).c_str());
  expectCloseToFull(full, adaptive, {identical, same_object, worst, sum}, adaptive.pulses_refined_settled);
}

TEST(EdgeRefinement, LocalRefinementTracesTheCellsAnEdgeCrossesAndKeepsTheEchoes) {
  // The scene above: a bright board before a dark wall 0.3 m behind it (bleeding) and a grey panel
  // at 4 m (inflation), 0.25 s of the Avia's pattern, refined whole and locally.
  AnalyticCaster caster;
  caster.rects = {wall(6.0, 0.9f, 1, -1, true), wall(6.3, 0.2f, 2), wall(4.0, 0.6f, 3, 1, false)};
  const LidarSimResult full = scan(caster, 0.0, EdgeRefinement::kFull);
  const LidarSimResult local = scan(caster, 0.0, EdgeRefinement::kLocal);
  // The same pulses are refined (the straddle test is the first pass's); each traces the edge
  // sub-rays of its mixed cells only, well under half of them here.
  ASSERT_GT(full.pulses_refined, full.pulses / 100);
  EXPECT_EQ(local.pulses_refined, full.pulses_refined);
  EXPECT_EQ(local.rays_traced, local.pulses * 41 + local.edge_rays_traced);
  EXPECT_GT(local.edge_rays_traced, local.pulses_refined * 256 / 10);
  EXPECT_LT(local.edge_rays_traced, local.pulses_refined * 256 / 2);
  // Pulse by pulse: the unrefined ones are identical; the refined ones report the same surface at
  // nearly the same range.
  ASSERT_EQ(local.cloud.size(), full.pulses);
  ASSERT_EQ(full.cloud.size(), full.pulses);
  const auto [identical, same_object, worst, sum] = compareClouds(full, local);
  std::printf("local refinement: %llu edge sub-rays of %llu (%.1f %%) for %llu refined pulses; %zu of %zu points "
              "identical, %zu the same object, range change mean %.3f mm, worst %.1f mm; labels (true, inflation, "
              "bleeding, erosion) %s -> %s\n",
              static_cast<unsigned long long>(local.edge_rays_traced),
              static_cast<unsigned long long>(full.pulses_refined * 256),
              100.0 * static_cast<double>(local.edge_rays_traced) / static_cast<double>(full.pulses_refined * 256),
              static_cast<unsigned long long>(local.pulses_refined), identical, full.cloud.size(), same_object,
              1e3 * sum / full.cloud.size(), 1e3 * worst, labelText(full).c_str(), labelText(local).c_str());
  expectCloseToFull(full, local, {identical, same_object, worst, sum}, full.pulses_refined);
  // Every choice depends on the pulse alone: one thread gives the same cloud.
  const LidarSimResult one = scan(caster, 0.0, EdgeRefinement::kLocal, 1);
  ASSERT_EQ(one.cloud.size(), local.cloud.size());
  for (std::size_t i = 0; i < one.cloud.size(); ++i) {
    ASSERT_EQ(one.cloud.points[i], local.cloud.points[i]) << "point " << i;
    ASSERT_EQ(one.cloud.intensity[i], local.cloud.intensity[i]) << "point " << i;
  }
}

TEST(EdgeRefinement, RefusesAnEdgeSubRayCountOutOfRange) {
  LidarSimOptions o;
  o.edge_sub_rays = -1;
  EXPECT_THROW(o.check(), Error);
  o.edge_sub_rays = 5000;
  EXPECT_THROW(o.check(), Error);
  o.edge_sub_rays = 0;
  EXPECT_NO_THROW(o.check());
  o.edge_settle_tolerance = -0.01;
  EXPECT_THROW(o.check(), Error);
  o.edge_settle_tolerance = 1.5;
  EXPECT_THROW(o.check(), Error);
  o.edge_settle_tolerance = 0.0;
  EXPECT_NO_THROW(o.check());
  // Settling orders the whole set's sub-rays; local refinement traces cells of it.
  o.edge_settle_tolerance = 0.03;
  o.edge_refinement = EdgeRefinement::kLocal;
  EXPECT_THROW(o.check(), Error);
  o.edge_refinement = EdgeRefinement::kFull;
  EXPECT_NO_THROW(o.check());
  EXPECT_EQ(parseEdgeRefinement("local"), EdgeRefinement::kLocal);
  EXPECT_EQ(parseEdgeRefinement("full"), EdgeRefinement::kFull);
  EXPECT_THROW(parseEdgeRefinement("half"), Error);
}
