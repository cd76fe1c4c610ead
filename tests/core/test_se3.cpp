// SE(3)/SO(3) exp/log, boxplus (Eq. 7), metrics and the seeded perturbation.
#include <gtest/gtest.h>

#include <random>

#include "mfcalib/core/error.hpp"
#include "mfcalib/core/metrics.hpp"
#include "mfcalib/core/se3.hpp"

using namespace mfcalib;

namespace {
Vector6d randomTangent(std::mt19937_64& rng, double scale) {
  std::normal_distribution<double> n(0.0, scale);
  Vector6d xi;
  for (int i = 0; i < 6; ++i) xi[i] = n(rng);
  return xi;
}
}  // namespace

TEST(So3, ExpLogRoundTrip) {
  std::mt19937_64 rng(1);
  for (int i = 0; i < 1000; ++i) {
    Eigen::Vector3d phi = randomTangent(rng, 1.0).head<3>();
    if (phi.norm() > 3.1) continue;
    EXPECT_LT((so3Log(so3Exp(phi)) - phi).norm(), 1e-10);
  }
  // Near zero and near pi.
  const Eigen::Vector3d tiny(1e-12, -2e-12, 3e-12);
  EXPECT_LT((so3Log(so3Exp(tiny)) - tiny).norm(), 1e-20);
  const Eigen::Vector3d half_turn = Eigen::Vector3d(0, 0, 1) * (M_PI - 1e-9);
  EXPECT_NEAR(so3Log(so3Exp(half_turn)).norm(), M_PI - 1e-9, 1e-7);
}

TEST(So3, ExpMatchesAngleAxis) {
  const Eigen::Vector3d axis = Eigen::Vector3d(1, 2, -0.5).normalized();
  const Eigen::Matrix3d R = so3Exp(axis * 0.7);
  EXPECT_LT((R - Eigen::AngleAxisd(0.7, axis).toRotationMatrix()).norm(), 1e-14);
}

TEST(Se3, ExpLogRoundTripAndJacobianInverse) {
  std::mt19937_64 rng(2);
  for (int i = 0; i < 1000; ++i) {
    const Vector6d xi = randomTangent(rng, 0.8);
    if (xi.head<3>().norm() > 3.0) continue;
    EXPECT_LT((se3Log(se3Exp(xi)) - xi).norm(), 1e-9);
    const Eigen::Vector3d phi = xi.head<3>();
    EXPECT_LT((so3LeftJacobian(phi) * so3LeftJacobianInverse(phi) - Eigen::Matrix3d::Identity()).norm(), 1e-10);
  }
}

TEST(Se3, BoxplusIsLeftPerturbation) {
  std::mt19937_64 rng(3);
  const Isometry3d T_hat = se3Exp(randomTangent(rng, 0.5));
  const Vector6d delta = randomTangent(rng, 0.1);
  const Isometry3d T = boxplus(T_hat, delta);
  EXPECT_LT((T.matrix() - (se3Exp(delta) * T_hat).matrix()).norm(), 1e-14);
  EXPECT_LT((boxminus(T, T_hat) - delta).norm(), 1e-10);
  // A point maps consistently through composition and inverse: T_a_b * T_b_a = I.
  const Eigen::Vector3d p(1, -2, 3);
  EXPECT_LT((T.inverse() * (T * p) - p).norm(), 1e-12);
}

TEST(Se3, IsometryFromMatrixRejectsNonRigid) {
  Eigen::Matrix4d M = Eigen::Matrix4d::Identity();
  EXPECT_NO_THROW(isometryFromMatrix(M));
  M(0, 0) = 2.0;
  EXPECT_THROW(isometryFromMatrix(M), Error);
  M = Eigen::Matrix4d::Identity();
  M(3, 0) = 0.5;
  EXPECT_THROW(isometryFromMatrix(M), Error);
  M = Eigen::Matrix4d::Identity();
  M(2, 2) = -1.0;  // reflection
  EXPECT_THROW(isometryFromMatrix(M), Error);
}

TEST(Metrics, KnownErrors) {
  Isometry3d gt = Isometry3d::Identity();
  gt.translation() << 0.1, 0.2, 0.3;
  Isometry3d T = gt;
  T.linear() = Eigen::AngleAxisd(2.0 * M_PI / 180.0, Eigen::Vector3d::UnitY()).toRotationMatrix();
  T.translation() += Eigen::Vector3d(0.03, 0.04, 0.0);
  EXPECT_NEAR(rotationErrorDeg(T, gt), 2.0, 1e-10);
  EXPECT_NEAR(translationErrorCm(T, gt), 5.0, 1e-10);
  EXPECT_NEAR(rotationErrorDeg(gt, gt), 0.0, 1e-12);
  // Small angles keep their precision (acos alone would give ~1e-6 deg of noise).
  T.linear() = Eigen::AngleAxisd(1e-7, Eigen::Vector3d::UnitX()).toRotationMatrix();
  EXPECT_NEAR(rotationErrorDeg(T, gt), 1e-7 * 180.0 / M_PI, 1e-15);
}

TEST(Perturbation, ExactMagnitudeAndSeeded) {
  Isometry3d base = se3Exp((Vector6d() << 0.1, -0.2, 0.3, 0.05, 0.02, -0.1).finished());
  Eigen::Vector3d mean_axis = Eigen::Vector3d::Zero();
  for (std::uint64_t seed = 0; seed < 2000; ++seed) {
    const Perturbation p = makePerturbation(5.0, 0.10, seed);
    const Isometry3d T = applyPerturbation(base, p);
    const PoseError e = poseError(T, base);
    ASSERT_NEAR(e.rotation_deg, 5.0, 1e-9);
    ASSERT_NEAR(e.translation_cm, 10.0, 1e-9);
    mean_axis += p.axis;
  }
  // Uniform axes average to ~0 (2000 samples: |mean| ~ 1/sqrt(3*2000) per axis).
  EXPECT_LT((mean_axis / 2000.0).norm(), 0.06);
  // Same seed, same draw; different seed, different draw.
  const Perturbation a = makePerturbation(5.0, 0.1, 42), b = makePerturbation(5.0, 0.1, 42),
                     c = makePerturbation(5.0, 0.1, 43);
  EXPECT_EQ(a.axis, b.axis);
  EXPECT_EQ(a.direction, b.direction);
  EXPECT_NE(a.axis, c.axis);
}
