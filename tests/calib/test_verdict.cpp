// The verdict (search/verdict.hpp) at a fine-stage run that ends at the truth of an analytic scene:
// it converges as it is, and the held-back refinement's shift counts in what the bounds judge
// (verdict.count_refine_shift): a shift beyond the bounds makes the run unconstrained, with a
// reason that says the data disagree; one well within them changes nothing; off, it is ignored.
#include <gtest/gtest.h>

#include "mfcalib/calib/registration/fine_stage.hpp"
#include "mfcalib/calib/search/verdict.hpp"
#include "synthetic_scene.hpp"

using namespace mfcalib;
using namespace mfcalib::calib;

namespace {

struct Fixture {
  std::vector<CalibrationView> views;
  std::vector<std::vector<MatchPoint>> points;
  FineOutcome run;
  SolverOptions solver;
};

Fixture runAtTheTruth() {
  Fixture f;
  f.views.push_back(synth::makeView(synth::boxScene(), 41, /*inflate=*/false));
  std::vector<MatchPoint> pts;
  const LidarEdges& e = f.views[0].lidar_edges;
  for (std::size_t i = 0; i < e.points.size(); ++i) {
    MatchPoint m;
    m.P = e.points[i].point;
    m.direction = e.points[i].direction;
    m.type = e.points[i].type;
    m.source = static_cast<int>(i);
    pts.push_back(m);
  }
  f.points.push_back(pts);
  f.solver.num_threads = 1;
  const MatcherOptions matcher;
  const NoiseModelOptions noise;
  const Isometry3d T = synth::testExtrinsic();
  f.run = fineStage(f.views, f.points, {f.views[0].camera}, T, T, FineStageOptions{}, {matcher, f.solver, noise});
  return f;
}

// A shift of `deg` about the camera's y axis, in the verdict's tangent (rotation rad first).
Vector6d turn(double deg) {
  Vector6d d = Vector6d::Zero();
  d(1) = deg * M_PI / 180.0;
  return d;
}

}  // namespace

TEST(Verdict, TheHeldBackRefinementsShiftCountsInTheBounds) {
  const Fixture f = runAtTheTruth();
  ASSERT_TRUE(f.run.settled()) << f.run.reason;
  const Matrix6d no_jackknife = Matrix6d::Zero();
  VerdictOptions o;
  ASSERT_TRUE(o.count_refine_shift);

  const Vector6d none = Vector6d::Zero();
  const VerdictResult plain = judge(VerdictInput{f.views, f.points, f.run, no_jackknife, none}, o, f.solver);
  ASSERT_TRUE(plain.failure.ok()) << plain.failure.why;
  EXPECT_LT(plain.worst_direction_ratio, 0.5);
  EXPECT_FALSE(plain.subsets_disagree);

  // A tenth of the rotation bound: within it, counted or not.
  const Vector6d small = turn(0.01);
  const VerdictResult within = judge(VerdictInput{f.views, f.points, f.run, no_jackknife, small}, o, f.solver);
  EXPECT_TRUE(within.failure.ok()) << within.failure.why;
  EXPECT_GT(within.worst_direction_ratio, plain.worst_direction_ratio);
  EXPECT_GT(within.reported_sigma_rotation_deg.y(), plain.reported_sigma_rotation_deg.y());

  // Three times the bound: the subsets disagree on the pose.
  const Vector6d large = turn(0.3);
  const VerdictResult over = judge(VerdictInput{f.views, f.points, f.run, no_jackknife, large}, o, f.solver);
  EXPECT_EQ(over.failure.reason, FailureReason::kUnconstrained) << over.failure.why;
  EXPECT_TRUE(over.subsets_disagree);
  EXPECT_NEAR(over.worst_direction_ratio, 3.0, 0.1);
  EXPECT_NE(over.failure.why.find("the held-back edges move the pose 0.3 deg"), std::string::npos) << over.failure.why;
  EXPECT_NEAR(over.reported_sigma_rotation_deg.y(), 0.3, 0.02);

  o.count_refine_shift = false;
  const VerdictResult ignored = judge(VerdictInput{f.views, f.points, f.run, no_jackknife, large}, o, f.solver);
  EXPECT_TRUE(ignored.failure.ok()) << ignored.failure.why;
  EXPECT_EQ(ignored.worst_direction_ratio, plain.worst_direction_ratio);
}
