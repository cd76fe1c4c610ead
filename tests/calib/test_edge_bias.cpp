// The edge-bias covariance (search/edge_bias.hpp) against Monte Carlo: shift the image lines of each
// edge type and each region cell by random offsets, re-solve, and compare the spread of the poses
// with the covariance the model predicts.
#include <gtest/gtest.h>

#include <map>
#include <random>
#include <tuple>

#include "mfcalib/calib/search/edge_bias.hpp"
#include "mfcalib/core/error.hpp"
#include "synthetic_scene.hpp"

using namespace mfcalib;
using namespace mfcalib::calib;

namespace {

struct Problem {
  std::vector<LineResidual> residuals;
  std::vector<EdgeType> types;
};

// Exact point-to-line residuals of the box scene, the segments dealt to the three edge types.
Problem boxProblem(const CameraModel& cam, const Isometry3d& T) {
  Problem p;
  std::vector<std::size_t> segment;
  p.residuals = synth::exactResiduals(synth::boxScene(), cam, T, &segment);
  for (std::size_t s : segment) p.types.push_back(static_cast<EdgeType>(s % 3));
  return p;
}

Matrix6d predicted(const Problem& p, const CameraModel& cam, const Isometry3d& T, const SolverOptions& so,
                   const EdgeBiasOptions& o) {
  const auto rows = tangentRows(p.residuals, {cam}, T, so);
  return edgeBiasCovariance(p.residuals, rows, p.types, o);
}

}  // namespace

TEST(EdgeBias, CovarianceMatchesTheSpreadOfShiftedSolves) {
  const CameraModel cam = synth::testCamera();
  const Isometry3d T = synth::testExtrinsic();
  const Problem p = boxProblem(cam, T);
  ASSERT_GT(p.residuals.size(), 300u);
  SolverOptions so;
  so.loss = RobustLoss::kNone;
  EdgeBiasOptions o;
  o.type_shift_px = 0.4;
  o.region_shift_px = 0.3;
  o.region_cell_px = 160.0;
  const Matrix6d C = predicted(p, cam, T, so, o);

  std::mt19937_64 rng(11);
  std::normal_distribution<double> n01(0.0, 1.0);
  const int trials = 400;
  Matrix6d S = Matrix6d::Zero();
  for (int k = 0; k < trials; ++k) {
    std::map<std::tuple<int, long, long>, Eigen::Vector2d> region;
    std::map<int, Eigen::Vector2d> type;
    std::vector<LineResidual> shifted = p.residuals;
    for (std::size_t i = 0; i < shifted.size(); ++i) {
      const int t = static_cast<int>(p.types[i]);
      const auto key = std::make_tuple(t, static_cast<long>(std::floor(shifted[i].q.y() / o.region_cell_px)),
                                       static_cast<long>(std::floor(shifted[i].q.x() / o.region_cell_px)));
      if (!type.count(t)) type[t] = o.type_shift_px * Eigen::Vector2d(n01(rng), n01(rng));
      if (!region.count(key)) region[key] = o.region_shift_px * Eigen::Vector2d(n01(rng), n01(rng));
      shifted[i].q += type[t] + region[key];
    }
    const SolverResult r = solvePose(shifted, {cam}, T, so);
    ASSERT_TRUE(r.usable) << r.message;
    const Vector6d d = boxminus(r.T_camera_lidar, T);
    S += d * d.transpose();
  }
  S /= trials;
  // Every axis's variance within the sampling error of 400 draws (about 7 % RMS per variance) and
  // the model's linearisation: 25 %.
  for (int a = 0; a < 6; ++a) {
    ASSERT_GT(C(a, a), 0.0) << a;
    EXPECT_NEAR(S(a, a) / C(a, a), 1.0, 0.25) << "axis " << a << ": Monte Carlo " << S(a, a) << ", model " << C(a, a);
  }
}

TEST(EdgeBias, IsZeroWhenOffAndScalesWithTheShiftSquared) {
  const CameraModel cam = synth::testCamera();
  const Isometry3d T = synth::testExtrinsic();
  const Problem p = boxProblem(cam, T);
  SolverOptions so;
  EdgeBiasOptions o;
  o.type_shift_px = o.region_shift_px = 0.0;
  EXPECT_EQ(predicted(p, cam, T, so, o), Matrix6d::Zero());
  o.type_shift_px = 0.2;
  const Matrix6d a = predicted(p, cam, T, so, o);
  o.type_shift_px = 0.4;
  const Matrix6d b = predicted(p, cam, T, so, o);
  EXPECT_GT(a.trace(), 0.0);
  EXPECT_LT((b - 4.0 * a).norm(), 1e-9 * b.norm());
  // Region shifts of cells that hold many points cost more than the same shift per type only when
  // the cells are independent: with one cell covering the whole image they equal a type shift.
  EdgeBiasOptions r;
  r.type_shift_px = 0.0;
  r.region_shift_px = 0.4;
  r.region_cell_px = 1e6;
  EXPECT_LT((predicted(p, cam, T, so, r) - b).norm(), 1e-9 * b.norm());
}

TEST(EdgeBias, RefusesNegativeShiftsAndMismatchedInputs) {
  EdgeBiasOptions o;
  o.type_shift_px = -0.1;
  EXPECT_THROW(o.check(), Error);
  o = EdgeBiasOptions{};
  o.region_cell_px = 0.0;
  EXPECT_THROW(o.check(), Error);
  o = EdgeBiasOptions{};
  EXPECT_THROW(edgeBiasCovariance({LineResidual{}}, {}, {}, o), Error);
}
