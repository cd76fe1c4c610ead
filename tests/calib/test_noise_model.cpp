// The noise model of Sec. III-C-2: point covariance, projection Jacobian, residual sigma.
#include <gtest/gtest.h>

#include "mfcalib/calib/registration/noise_model.hpp"
#include "synthetic_scene.hpp"

using namespace mfcalib;
using namespace mfcalib::calib;

TEST(NoiseModel, PointCovarianceSeparatesRangeAndBearing) {
  const Eigen::Vector3d P(10, 0, 0);
  const Eigen::Matrix3d S = lidarPointCovariance(P, 0.02, 0.001);
  EXPECT_NEAR(S(0, 0), 0.02 * 0.02, 1e-15);      // along the ray: range noise
  EXPECT_NEAR(S(1, 1), 100 * 1e-6, 1e-15);       // across: d^2 sigma_w^2
  EXPECT_NEAR(S(2, 2), 100 * 1e-6, 1e-15);
  EXPECT_NEAR(S(0, 1), 0.0, 1e-15);
}

TEST(NoiseModel, ProjectionJacobianMatchesFiniteDifferences) {
  const CameraModel cam = synth::testCamera();
  const Eigen::Vector3d P(0.8, -0.5, 4.0);
  Eigen::Matrix<double, 2, 3> J;
  ASSERT_TRUE(projectionJacobian(cam, P, &J));
  for (int k = 0; k < 3; ++k) {
    Eigen::Vector3d d = Eigen::Vector3d::Zero();
    d[k] = 1e-6;
    const Eigen::Vector2d num = (cam.project(P + d) - cam.project(P - d)) / 2e-6;
    EXPECT_NEAR(num.x(), J(0, k), 1e-4);
    EXPECT_NEAR(num.y(), J(1, k), 1e-4);
  }
  EXPECT_FALSE(projectionJacobian(cam, Eigen::Vector3d(0, 0, -1), &J));
}

TEST(NoiseModel, ResidualSigmaGrowsWithBearingNoiseAndFallsBackToPixelNoise) {
  const CameraModel cam = synth::testCamera();
  const Isometry3d T = synth::testExtrinsic();
  const Eigen::Vector3d P(8, 0.5, 0.3);
  NoiseModelOptions o;
  o.pixel_sigma_px = 0.5;
  o.bearing_sigma_deg = 0.0;
  // Range noise along the ray barely moves the projection (it is along the camera ray up to the baseline).
  const double s0 = residualSigma(cam, T, P, Eigen::Vector2d(1, 0), 0.02, o);
  EXPECT_NEAR(s0, 0.5, 0.01);
  o.bearing_sigma_deg = 0.05;
  // Bearing noise d * sigma_w at 8 m, seen at f = 1000 px / ~8 m: about 0.87 px along any normal.
  const double s1 = residualSigma(cam, T, P, Eigen::Vector2d(1, 0), 0.02, o);
  EXPECT_NEAR(s1, std::sqrt(0.25 + std::pow(1000 * 0.05 * M_PI / 180, 2)), 0.05);
  o.enabled = false;
  EXPECT_EQ(residualSigma(cam, T, P, Eigen::Vector2d(1, 0), 0.02, o), 0.5);
}
