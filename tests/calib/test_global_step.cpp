// The global step's restarts (search/global_step.hpp, rotationHypotheses): the best pose turned by
// global_step.rotation_deg and a third of it about each camera axis, both ways, and nothing when off.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>

#include "mfcalib/calib/search/global_step.hpp"
#include "mfcalib/calib/calibrator.hpp"
#include "mfcalib/core/metrics.hpp"

using namespace mfcalib;
using namespace mfcalib::calib;

TEST(GlobalStep, TurnsTheBestPoseAboutEachCameraAxisBothWaysAtTwoAngles) {
  Isometry3d best = Isometry3d::Identity();
  best.linear() = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  best.translation() = Eigen::Vector3d(0.1, -0.2, 0.3);
  GlobalStepOptions o;
  o.rotation_deg = 1.5;
  const std::vector<Isometry3d> h = rotationHypotheses(best, o);
  ASSERT_EQ(h.size(), 12u);
  for (std::size_t k = 0; k < h.size(); ++k) {
    const double angle = k < 6 ? 0.5 : 1.5;
    EXPECT_NEAR(rotationErrorDeg(h[k], best), angle, 1e-9) << k;
    // A left perturbation: about the camera axis k / 2 % 3, in the camera frame.
    const Eigen::AngleAxisd d(h[k].linear() * best.linear().transpose());
    const int axis = static_cast<int>(k / 2 % 3);
    EXPECT_NEAR(std::abs(d.axis()[axis]), 1.0, 1e-9) << k;
    // Both ways: consecutive restarts turn opposite ways.
    if (k % 2 == 1) {
      const Eigen::AngleAxisd prev(h[k - 1].linear() * best.linear().transpose());
      EXPECT_LT((prev.angle() * prev.axis()).dot(d.angle() * d.axis()), 0.0) << k;
    }
  }
  o.rotation_deg = 0.0;
  EXPECT_TRUE(rotationHypotheses(best, o).empty());
}

TEST(GlobalStep, OptionsAreChecked) {
  GlobalStepOptions o;
  o.rotation_deg = -1.0;
  EXPECT_THROW(o.check(), std::exception);
  o = GlobalStepOptions{};
  o.rounds = 11;
  EXPECT_THROW(o.check(), std::exception);
  o = GlobalStepOptions{};
  o.min_z = -0.5;
  EXPECT_THROW(o.check(), std::exception);
  o = GlobalStepOptions{};
  o.below_fraction = 1.5;
  EXPECT_THROW(o.check(), std::exception);
  EXPECT_NO_THROW(GlobalStepOptions{}.check());
  CalibratorOptions c;  // the calibrator checks its stages' options
  c.global_step.rounds = 11;
  EXPECT_THROW(c.check(), std::exception);
}
