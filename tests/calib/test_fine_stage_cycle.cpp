// The fine stage's cycle test (fine_stage.hpp): a pose that comes back to where it was a few rounds
// before has settled (the match sets cycle), one that keeps drifting has not.
#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include "mfcalib/calib/registration/fine_stage.hpp"

namespace mfcalib::calib {
namespace {

using Poses = std::vector<Isometry3d, Eigen::aligned_allocator<Isometry3d>>;

// A pose moved along x by `cm` and turned about z by `deg`.
Isometry3d pose(double cm, double deg) {
  Isometry3d T = Isometry3d::Identity();
  T.translate(Eigen::Vector3d(0.01 * cm, 0.0, 0.0));
  T.rotate(Eigen::AngleAxisd(deg * M_PI / 180.0, Eigen::Vector3d::UnitZ()));
  return T;
}

// Rounds 0..n-1 of a cycle with the given period: steps of 0.16 cm and 0.005 deg, as on road-b.
Poses cycle(int period, int n) {
  Poses p;
  for (int k = 0; k < n; ++k) p.push_back(pose(0.16 * (k % period), 0.005 * (k % period)));
  return p;
}

constexpr double kRot = 0.001, kCm = 0.01;  // the calibrator's default absolute bounds

TEST(FineStageCycle, FindsThePeriodUpToTheLongestLookedFor) {
  for (int period = 2; period <= 6; ++period) {
    const Poses p = cycle(period, 12);
    const Isometry3d next = pose(0.16 * (12 % period), 0.005 * (12 % period));
    EXPECT_EQ(cyclePeriod(p, next, 6, kRot, kCm), period) << "period " << period;
  }
  // Road-b's period of 5 was missed when only 2-3 rounds back were looked at.
  const Poses p = cycle(5, 12);
  EXPECT_EQ(cyclePeriod(p, pose(0.16 * 2, 0.005 * 2), 3, kRot, kCm), 0);
}

TEST(FineStageCycle, ADriftIsNoCycle) {
  Poses p;
  for (int k = 0; k < 12; ++k) p.push_back(pose(0.05 * k, 0.0));
  EXPECT_EQ(cyclePeriod(p, pose(0.05 * 12, 0.0), 6, kRot, kCm), 0);
  // Nor is coming back short of the bounds (0.02 cm from the pose two rounds before).
  Poses q{pose(0.0, 0.0), pose(0.3, 0.0)};
  EXPECT_EQ(cyclePeriod(q, pose(0.02, 0.0), 6, kRot, kCm), 0);
  EXPECT_EQ(cyclePeriod(q, pose(0.005, 0.0), 6, kRot, kCm), 2);
}

TEST(FineStageCycle, TheLastRoundAloneIsNoCycle) {
  // Standing still for one round is the ordinary convergence test's business, not a cycle.
  const Poses p{pose(0.0, 0.0), pose(1.0, 0.1)};
  EXPECT_EQ(cyclePeriod(p, pose(1.0, 0.1), 6, kRot, kCm), 0);
  EXPECT_EQ(cyclePeriod({}, pose(0.0, 0.0), 6, kRot, kCm), 0);
}

}  // namespace
}  // namespace mfcalib::calib
