// The region jackknife (search/jackknife.hpp): a spread of the leave-one-group-out solves where the
// regions disagree, none where they agree, and no solve of an empty problem when one group holds
// every match.
#include <gtest/gtest.h>

#include "mfcalib/calib/search/jackknife.hpp"
#include "synthetic_scene.hpp"

using namespace mfcalib;
using namespace mfcalib::calib;


TEST(Jackknife, RegionsThatAgreeGiveNoSpreadAndOnesThatDisagreeDo) {
  const CameraModel cam = synth::testCamera();
  const Isometry3d T = synth::testExtrinsic();
  std::vector<LineResidual> r = synth::exactResiduals(synth::boxScene(), cam, T);
  ASSERT_GT(r.size(), 300u);
  SolverOptions so;
  so.loss = RobustLoss::kNone;
  so.num_threads = 1;
  JackknifeOptions o;
  const JackknifeResult agree = regionJackknife(r, {cam}, T, so, o);
  ASSERT_TRUE(agree.computed);
  EXPECT_LT(agree.covariance.diagonal().cwiseSqrt().maxCoeff(), 1e-5);
  // The left half of the image 2 px off: leaving it out or in moves the pose.
  for (auto& x : r)
    if (x.q.x() < 640.0) x.q += 2.0 * x.n;
  const JackknifeResult disagree = regionJackknife(r, {cam}, T, so, o);
  ASSERT_TRUE(disagree.computed);
  EXPECT_GT(disagree.covariance.diagonal().cwiseSqrt().maxCoeff(), 1e-4);
}

TEST(Jackknife, OneGroupHoldingEveryMatchIsNoJackknife) {
  const CameraModel cam = synth::testCamera();
  const Isometry3d T = synth::testExtrinsic();
  std::vector<LineResidual> r = synth::exactResiduals(synth::boxScene(), cam, T);
  // Every match in one 160 px cell: every group but one is empty, and leaving that one out leaves
  // nothing to solve with.
  for (auto& x : r) x.q = Eigen::Vector2d(100.0, 100.0) + 0.01 * x.q;
  SolverOptions so;
  so.num_threads = 1;
  JackknifeResult out;
  EXPECT_NO_THROW(out = regionJackknife(r, {cam}, T, so, JackknifeOptions{}));
  EXPECT_FALSE(out.computed);
  EXPECT_EQ(out.solves, 0);
}
