// The region jackknife (search/jackknife.hpp): a spread of the leave-one-group-out solves where the
// regions disagree, none where they agree, and no solve of an empty problem when one group holds
// every match.
#include <gtest/gtest.h>

#include "mfcalib/calib/search/jackknife.hpp"
#include "synthetic_scene.hpp"

using namespace mfcalib;
using namespace mfcalib::calib;

namespace {

// Exact residuals of the box scene at T, every `stride`-th sample point.
std::vector<LineResidual> boxResiduals(const CameraModel& cam, const Isometry3d& T) {
  std::vector<LineResidual> out;
  for (const auto& s : synth::boxScene())
    for (int i = 0; i <= 40; ++i) {
      const Eigen::Vector3d P = s.a + (s.b - s.a) * (i / 40.0);
      const Eigen::Vector3d P2 = P + (s.b - s.a).normalized() * 1e-3;
      if (!cam.inValidRegion(T * P, 5.0)) continue;
      const Eigen::Vector2d u = cam.project(T * P), d = (cam.project(T * P2) - u).normalized();
      LineResidual r;
      r.P = P;
      r.q = u;
      r.n = Eigen::Vector2d(-d.y(), d.x());
      r.sigma_px = 0.5;
      out.push_back(r);
    }
  return out;
}

}  // namespace

TEST(Jackknife, RegionsThatAgreeGiveNoSpreadAndOnesThatDisagreeDo) {
  const CameraModel cam = synth::testCamera();
  const Isometry3d T = synth::testExtrinsic();
  std::vector<LineResidual> r = boxResiduals(cam, T);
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
  std::vector<LineResidual> r = boxResiduals(cam, T);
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
