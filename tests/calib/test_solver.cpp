// The Ceres stage on SE(3): the manifold's Jacobians, the Hessian's tangent space, and recovery of a
// known pose from exact point-to-line residuals (Eq. 9).
#include <gtest/gtest.h>

#include <random>

#include "mfcalib/calib/registration/se3_manifold.hpp"
#include "mfcalib/calib/registration/solver.hpp"
#include "mfcalib/core/error.hpp"
#include "mfcalib/core/metrics.hpp"
#include "synthetic_scene.hpp"

using namespace mfcalib;
using namespace mfcalib::calib;

// Residuals: synth::exactResiduals with q slid 3 px along the line, so that it is not the
// projection of P itself.

TEST(Se3Manifold, PlusJacobianMatchesFiniteDifferences) {
  Se3LeftManifold m;
  double x[7];
  poseToParams(synth::testExtrinsic(), x);
  double J[42];
  ASSERT_TRUE(m.PlusJacobian(x, J));
  const double h = 1e-7;
  for (int c = 0; c < 6; ++c) {
    double dp[6] = {0, 0, 0, 0, 0, 0}, dm[6] = {0, 0, 0, 0, 0, 0}, xp[7], xm[7];
    dp[c] = h;
    dm[c] = -h;
    m.Plus(x, dp, xp);
    m.Plus(x, dm, xm);
    // Quaternion sign is continuous for small steps, so central differences are valid.
    for (int r = 0; r < 7; ++r) EXPECT_NEAR((xp[r] - xm[r]) / (2 * h), J[r * 6 + c], 1e-6) << r << "," << c;
  }
}

TEST(Se3Manifold, MinusInvertsPlusAndItsJacobianIsALeftInverse) {
  Se3LeftManifold m;
  double x[7], y[7], d[6] = {0.02, -0.01, 0.03, 0.1, -0.05, 0.2}, back[6];
  poseToParams(synth::testExtrinsic(), x);
  m.Plus(x, d, y);
  m.Minus(y, x, back);
  for (int i = 0; i < 6; ++i) EXPECT_NEAR(back[i], d[i], 1e-12);
  double P[42], M[42];
  m.PlusJacobian(x, P);
  m.MinusJacobian(x, M);
  const Eigen::Map<Eigen::Matrix<double, 7, 6, Eigen::RowMajor>> Pm(P);
  const Eigen::Map<Eigen::Matrix<double, 6, 7, Eigen::RowMajor>> Mm(M);
  EXPECT_LT(((Mm * Pm) - Matrix6d::Identity()).norm(), 1e-12);
  // Plus follows the paper's Eq. (7): Exp(d) * T.
  const Isometry3d expected = se3Exp(Eigen::Map<Vector6d>(d)) * synth::testExtrinsic();
  EXPECT_LT((paramsToPose(y).matrix() - expected.matrix()).norm(), 1e-12);
}

TEST(Solver, RecoversPoseFromExactResiduals) {
  const CameraModel cam = synth::testCamera();
  const Isometry3d T_true = synth::testExtrinsic();
  const auto res = synth::exactResiduals(synth::boxScene(), cam, T_true, nullptr, 3.0);
  ASSERT_GT(res.size(), 300u);
  const Isometry3d T0 = applyPerturbation(T_true, makePerturbation(1.0, 0.03, 7));
  SolverOptions o;
  o.loss = RobustLoss::kNone;
  const SolverResult r = solvePose(res, {cam}, T0, o);
  ASSERT_TRUE(r.usable) << r.message;
  const PoseError e = poseError(r.T_camera_lidar, T_true);
  EXPECT_LT(e.rotation_deg, 1e-6);
  EXPECT_LT(e.translation_cm, 1e-4);
  EXPECT_LT(r.final_cost, 1e-12);
  EXPECT_GT(r.initial_cost, 1.0);
  for (double z : lineResiduals(res, {cam}, r.T_camera_lidar)) EXPECT_NEAR(z, 0.0, 1e-6);
}

TEST(Solver, HessianIsInTheBoxplusTangent) {
  // J^T J from Ceres must equal the one from finite differences of z_i(Exp(d) * T) / sigma_i.
  const CameraModel cam = synth::testCamera();
  const Isometry3d T = synth::testExtrinsic();
  const auto res = synth::exactResiduals(synth::boxScene(), cam, T, nullptr, 3.0);
  SolverOptions o;
  o.loss = RobustLoss::kNone;
  o.max_iterations = 1;
  const SolverResult r = solvePose(res, {cam}, T, o);  // at the optimum: the pose stays put
  Matrix6d H = Matrix6d::Zero();
  const double h = 1e-6;
  for (std::size_t i = 0; i < res.size(); ++i) {
    Vector6d g;
    for (int c = 0; c < 6; ++c) {
      Vector6d d = Vector6d::Zero();
      d[c] = h;
      const double zp = lineResiduals(std::vector<LineResidual>{res[i]}, std::vector<CameraModel>{cam}, boxplus(T, d))[0];
      const double zm = lineResiduals(std::vector<LineResidual>{res[i]}, std::vector<CameraModel>{cam}, boxplus(T, -d))[0];
      g[c] = (zp - zm) / (2 * h) / res[i].sigma_px;
    }
    H += g * g.transpose();
  }
  EXPECT_LT((H - r.JtJ).norm() / H.norm(), 1e-5);
  EXPECT_LT((H - tangentHessian(res, {cam}, T, o)).norm() / H.norm(), 1e-5);
}

TEST(Solver, RobustLossResistsOutliers) {
  const CameraModel cam = synth::testCamera();
  const Isometry3d T_true = synth::testExtrinsic();
  auto res = synth::exactResiduals(synth::boxScene(), cam, T_true, nullptr, 3.0);
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-40.0, 40.0);
  const std::size_t n = res.size();
  for (std::size_t i = 0; i < n / 10; ++i) res[i * 10].q += Eigen::Vector2d(u(rng), u(rng));  // 10% gross outliers
  SolverOptions o;
  o.loss = RobustLoss::kCauchy;
  o.loss_scale = 1.0;
  o.max_iterations = 50;
  const SolverResult r = solvePose(res, {cam}, applyPerturbation(T_true, makePerturbation(0.5, 0.02, 9)), o);
  const PoseError e = poseError(r.T_camera_lidar, T_true);
  EXPECT_LT(e.rotation_deg, 0.02);
  EXPECT_LT(e.translation_cm, 0.3);
}

TEST(Solver, RejectsEmptyProblemAndBadOptions) {
  EXPECT_THROW(solvePose(std::vector<LineResidual>{}, std::vector<CameraModel>{synth::testCamera()}, Isometry3d::Identity(), SolverOptions{}), Error);
  SolverOptions o;
  o.loss_scale = 0.0;
  EXPECT_THROW(o.check(), Error);
  EXPECT_THROW(parseRobustLoss("tukey"), Error);
  EXPECT_EQ(parseRobustLoss("huber"), RobustLoss::kHuber);
}

TEST(Solver, TranslationPriorHoldsAnUnobservedPositionAndYieldsToData) {
  const CameraModel cam = synth::testCamera();
  const Isometry3d T_true = synth::testExtrinsic();
  const Isometry3d T0 = applyPerturbation(T_true, makePerturbation(1.0, 0.03, 7));
  const Eigen::Vector3d centre = T0.inverse().translation();  // the camera in the LiDAR frame at the guess
  SolverOptions o;
  o.loss = RobustLoss::kNone;
  ASSERT_DOUBLE_EQ(o.translation_prior_m, 0.10);
  // Data that determine everything: a 10 cm prior 3 cm off does not pull the result measurably.
  const auto res = synth::exactResiduals(synth::boxScene(), cam, T_true, nullptr, 3.0);
  const SolverResult r = solvePose(res, {cam}, T0, o, &centre);
  ASSERT_TRUE(r.usable) << r.message;
  EXPECT_LT(poseError(r.T_camera_lidar, T_true).translation_cm, 0.01);
  // The same scene 2 km away determines the rotation only: the position stays at the prior.
  std::vector<synth::Segment> far = synth::boxScene();
  for (auto& s : far) s.a *= 2000.0, s.b *= 2000.0;
  const auto res_far = synth::exactResiduals(far, cam, T_true, nullptr, 3.0);
  ASSERT_GT(res_far.size(), 100u);
  const SolverResult f = solvePose(res_far, {cam}, T0, o, &centre);
  ASSERT_TRUE(f.usable) << f.message;
  EXPECT_LT(poseError(f.T_camera_lidar, T_true).rotation_deg, 0.01);
  EXPECT_LT((f.T_camera_lidar.inverse().translation() - centre).norm(), 0.005);
  o.translation_prior_m = -1.0;
  EXPECT_THROW(o.check(), Error);
}
