// The choice among fine-stage runs (calib/src/run_choice.hpp): most matched points wins, an alias
// with as many matches but a looser fit neither wins nor makes the result ambiguous, a rival as
// good on both counts does.
#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include "../../calib/src/run_choice.hpp"

using namespace mfcalib;
using namespace mfcalib::calib;

namespace {

// A settled run at a pose `deg` degrees about z and `cm` along x from the identity, matching
// `fraction` of the points with robust cost `cost` per residual over 100 residuals.
FineOutcome run(double deg, double cm, double fraction, double cost) {
  FineOutcome f;
  f.T = Isometry3d::Identity();
  f.T.linear() = Eigen::AngleAxisd(deg * M_PI / 180.0, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  f.T.translation() = Eigen::Vector3d(cm / 100.0, 0.0, 0.0);
  f.settle = "converged";
  f.match_fraction = fraction;
  f.residuals.resize(100);
  f.final_cost = cost * 100.0;
  return f;
}

}  // namespace

TEST(RunChoice, MostMatchedWinsAndAnEqualRivalIsAmbiguous) {
  const CalibratorOptions o;
  const RunChoice c = chooseRun({run(0.0, 0.0, 0.70, 0.3), run(0.6, 5.0, 0.80, 0.3)}, o);
  EXPECT_EQ(c.best, 1u);
  EXPECT_TRUE(c.ambiguity.empty());  // 10 points of fraction apart: not a rival
  const RunChoice tie = chooseRun({run(0.0, 0.0, 0.738, 0.235), run(0.55, 4.6, 0.735, 0.26)}, o);
  EXPECT_EQ(tie.best, 0u);
  EXPECT_NE(tie.ambiguity.find("two alignments fit about equally well"), std::string::npos) << tie.ambiguity;
}

TEST(RunChoice, AnAliasWithALooserFitIsNotARival) {
  const CalibratorOptions o;
  // The open scene's case: the truth matches 73.8 % at 0.235 per residual, the alias 73.5 % at 0.47.
  const RunChoice c = chooseRun({run(0.55, 4.6, 0.735, 0.47), run(0.0, 0.0, 0.738, 0.235)}, o);
  EXPECT_EQ(c.best, 1u);
  EXPECT_TRUE(c.ambiguity.empty()) << c.ambiguity;
  // The alias matching a little more still loses to the much tighter fit within the margin ...
  const RunChoice d = chooseRun({run(0.55, 4.6, 0.745, 0.47), run(0.0, 0.0, 0.738, 0.235)}, o);
  EXPECT_EQ(d.best, 1u);
  EXPECT_TRUE(d.ambiguity.empty());
  // ... but not beyond it, where matching more points is what counts.
  const RunChoice e = chooseRun({run(0.55, 4.6, 0.80, 0.47), run(0.0, 0.0, 0.738, 0.235)}, o);
  EXPECT_EQ(e.best, 0u);
  // A huge ratio restores the matched-fraction-only rule: the alias is a rival again.
  CalibratorOptions loose;
  loose.ambiguity_cost_ratio = 1e9;
  EXPECT_FALSE(chooseRun({run(0.55, 4.6, 0.735, 0.47), run(0.0, 0.0, 0.738, 0.235)}, loose).ambiguity.empty());
}

TEST(RunChoice, FailedAndUnsettledRunsNeitherWinNorRival) {
  const CalibratorOptions o;
  FineOutcome failed = run(2.0, 10.0, 0.95, 0.1);
  failed.failure = FailureReason::kDiverged;
  FineOutcome moving = run(0.6, 5.0, 0.73, 0.1);  // a tighter fit, but still moving
  moving.settle.clear();
  const RunChoice c = chooseRun({failed, run(0.0, 0.0, 0.738, 0.235), moving}, o);
  EXPECT_TRUE(c.any_ok);
  EXPECT_EQ(c.best, 1u);
  EXPECT_TRUE(c.ambiguity.empty());
  // Nothing finished: the first run is reported, any_ok false.
  const RunChoice none = chooseRun({failed, failed}, o);
  EXPECT_FALSE(none.any_ok);
  EXPECT_EQ(none.best, 0u);
  // Two results closer than the ambiguity distances are one pose, not rivals.
  EXPECT_TRUE(chooseRun({run(0.0, 0.0, 0.738, 0.235), run(0.1, 1.0, 0.737, 0.24)}, o).ambiguity.empty());
}

TEST(RunChoice, ReportsHowFarTheRunsThatFitAboutAsWellLie) {
  const CalibratorOptions o;
  // The best run; one as good 0.6 deg / 20 cm away along x; one matching far fewer points; one with a
  // much looser fit; one that failed.
  std::vector<FineOutcome> runs = {run(0.0, 0.0, 0.32, 0.40), run(0.6, 20.0, 0.31, 0.42), run(2.0, 50.0, 0.20, 0.40),
                                   run(1.0, 30.0, 0.32, 0.90), run(3.0, 80.0, 0.33, 0.40)};
  runs[4].failure = FailureReason::kTooFewMatches;
  const RivalSpread s = equallyGoodSpread(runs, 0, o);
  EXPECT_EQ(s.runs, 1);
  EXPECT_NEAR(s.rotation_deg, 0.6, 1e-9);
  EXPECT_NEAR(s.translation_cm.x(), 20.0, 1e-9);
  EXPECT_NEAR(s.translation_cm.y(), 0.0, 1e-9);
  // Alone, or with an out-of-range index: nothing to report.
  EXPECT_EQ(equallyGoodSpread({runs[0]}, 0, o).runs, 0);
  EXPECT_EQ(equallyGoodSpread(runs, 9, o).runs, 0);
}
