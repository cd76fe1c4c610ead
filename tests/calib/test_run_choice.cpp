// The choice among fine-stage runs (search/run_choice.hpp): most matched points wins, an alias
// with as many matches but a looser fit neither wins nor makes the result ambiguous, a rival as
// good on both counts does.
#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include "mfcalib/calib/search/run_choice.hpp"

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
  const RunChoiceOptions o;
  const RunChoice c = chooseRun({run(0.0, 0.0, 0.70, 0.3), run(0.6, 5.0, 0.80, 0.3)}, o);
  EXPECT_EQ(c.best, 1u);
  EXPECT_TRUE(c.ambiguity.empty());  // 10 points of fraction apart: not a rival
  const RunChoice tie = chooseRun({run(0.0, 0.0, 0.738, 0.235), run(0.55, 4.6, 0.735, 0.26)}, o);
  EXPECT_EQ(tie.best, 0u);
  EXPECT_NE(tie.ambiguity.find("two alignments fit about equally well"), std::string::npos) << tie.ambiguity;
}

TEST(RunChoice, AnAliasWithALooserFitIsNotARival) {
  const RunChoiceOptions o;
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
  RunChoiceOptions loose;
  loose.ambiguity_cost_ratio = 1e9;
  EXPECT_FALSE(chooseRun({run(0.55, 4.6, 0.735, 0.47), run(0.0, 0.0, 0.738, 0.235)}, loose).ambiguity.empty());
}

TEST(RunChoice, FailedRunsNeitherWinNorRivalAndUnsettledOnesDoNotWin) {
  const RunChoiceOptions o;
  FineOutcome failed = run(2.0, 10.0, 0.95, 0.1);
  failed.failure = FailureReason::kDiverged;
  const RunChoice f = chooseRun({failed, run(0.0, 0.0, 0.738, 0.235)}, o);
  EXPECT_TRUE(f.any_ok);
  EXPECT_EQ(f.best, 1u);
  EXPECT_TRUE(f.ambiguity.empty());
  // A tighter fit that is still moving does not become the result, but a pose the data cannot
  // tell from it is a rival all the same (road-b's seed 28 said "converged" 22.8 cm off beside
  // unsettled runs that fit as well 10-12 cm from it).
  FineOutcome moving = run(0.6, 5.0, 0.73, 0.1);
  moving.settle.clear();
  const RunChoice c = chooseRun({failed, run(0.0, 0.0, 0.738, 0.235), moving}, o);
  EXPECT_EQ(c.best, 1u);
  EXPECT_FALSE(c.ambiguity.empty());
  // Unsettled and matching clearly fewer points: no rival.
  FineOutcome fewer = run(0.6, 5.0, 0.60, 0.1);
  fewer.settle.clear();
  EXPECT_TRUE(chooseRun({run(0.0, 0.0, 0.738, 0.235), fewer}, o).ambiguity.empty());
  // Nothing finished: the first run is reported, any_ok false.
  const RunChoice none = chooseRun({failed, failed}, o);
  EXPECT_FALSE(none.any_ok);
  EXPECT_EQ(none.best, 0u);
  // Two results closer than the ambiguity distances are one pose, not rivals.
  EXPECT_TRUE(chooseRun({run(0.0, 0.0, 0.738, 0.235), run(0.1, 1.0, 0.737, 0.24)}, o).ambiguity.empty());
}

TEST(RunChoice, ReportsHowFarTheRunsThatFitAboutAsWellLie) {
  const RunChoiceOptions o;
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

namespace {

// Matches of points `first`..`last - 1` (one view).
MatchResult matchedPoints(int first, int last) {
  MatchResult m;
  for (int i = first; i < last; ++i) {
    EdgeMatch e;
    e.point = i;
    m.matches.push_back(e);
  }
  return m;
}

}  // namespace

TEST(RunChoice, PairedMatchZCountsOnlyThePointsMatchedAtOneRunAlone) {
  FineOutcome a = run(0.0, 0.0, 0.5, 0.3), b = run(1.0, 0.0, 0.5, 0.3);
  // Both match points 0..99; b also 100..115, a also 116..119 (and 116 twice: counted once):
  // (16 - 4) / sqrt(20).
  a.matches = {matchedPoints(0, 100)};
  for (int i : {116, 116, 117, 118, 119}) a.matches[0].matches.push_back(matchedPoints(i, i + 1).matches[0]);
  b.matches = {matchedPoints(0, 116)};
  EXPECT_NEAR(pairedMatchZ(a, b), 12.0 / std::sqrt(20.0), 1e-12);
  EXPECT_NEAR(pairedMatchZ(b, a), -12.0 / std::sqrt(20.0), 1e-12);
  EXPECT_EQ(pairedMatchZ(a, a), 0.0);
  // The same counts matter more when the runs disagree on fewer points: 1000 common points and
  // 30 more at b change nothing in the fractions' noise but are z = 5.5 on the pair.
  FineOutcome c = run(0.0, 0.0, 0.5, 0.3), d = run(1.0, 0.0, 0.5, 0.3);
  c.matches = {matchedPoints(0, 1000)};
  d.matches = {matchedPoints(0, 1030)};
  EXPECT_NEAR(pairedMatchZ(c, d), std::sqrt(30.0), 1e-12);
}

TEST(RunChoice, ARivalOnlyRunNeverWinsButStillMakesTheResultAmbiguous) {
  const RunChoiceOptions o;
  std::vector<FineOutcome> runs{run(0.0, 0.0, 0.643, 0.3), run(1.18, 6.6, 0.672, 0.3)};
  EXPECT_EQ(chooseRun(runs, o).best, 1u) << "premise: the most matched run wins";
  runs[1].rival_only = true;  // a global-step restart not significantly better (a roll alias)
  EXPECT_EQ(mostMatched(runs), 0u);
  const RunChoice c = chooseRun(runs, o);
  EXPECT_EQ(c.best, 0u);
  EXPECT_NE(c.ambiguity.find("two alignments fit about equally well"), std::string::npos) << c.ambiguity;
  EXPECT_EQ(equallyGoodSpread(runs, 0, o).runs, 1);
  // A rival-only run with a much tighter fit within the margin does not take over either.
  runs[1].final_cost = 0.1 * 100.0;
  EXPECT_EQ(chooseRun(runs, o).best, 0u);
}

TEST(RunChoice, TheRuleIsAppliedAgainAtTheRefinedPoseWithTheFitTheOtherRunsShare) {
  const RunChoiceOptions o;
  // Before the refinement the chosen run and a rival that fits as well lie 0.2 deg / 2 cm apart:
  // one pose, not rivals.
  std::vector<FineOutcome> runs{run(0.0, 0.0, 0.85, 0.105), run(0.2, 2.0, 0.85, 0.104)};
  EXPECT_TRUE(chooseRun(runs, o).ambiguity.empty());
  const RunFit before = fitOf(runs[0]);
  EXPECT_DOUBLE_EQ(before.match_fraction, 0.85);
  EXPECT_DOUBLE_EQ(before.cost_per_residual, 0.105);
  // The refinement, on more points, moves the result 2 cm the other way and reports its own fit
  // on those points (fewer matched, a looser cost): the rival now lies 4 cm from the result.
  runs[0] = run(0.0, -2.0, 0.72, 0.215);
  const std::string m = rivalMessage(runs, 0, o, &before);
  EXPECT_NE(m.find("two alignments fit about equally well: 85% and 85%"), std::string::npos) << m;
  EXPECT_NE(m.find("4 cm apart"), std::string::npos) << m;
  // The spread reports the same run, compared with the same fit.
  const RivalSpread s = equallyGoodSpread(runs, 0, o, &before);
  EXPECT_EQ(s.runs, 1);
  EXPECT_NEAR(s.translation_cm.x(), 4.0, 1e-9);
  // Compared with the refined run's own fit on other points, a run fitting clearly worse than the
  // chosen one did would count as about as good: the fit of the shared points is what decides.
  std::vector<FineOutcome> worse{run(0.0, -2.0, 0.72, 0.215), run(0.6, 5.0, 0.74, 0.30)};
  EXPECT_FALSE(rivalMessage(worse, 0, o).empty());
  EXPECT_TRUE(rivalMessage(worse, 0, o, &before).empty());
  EXPECT_EQ(equallyGoodSpread(worse, 0, o, &before).runs, 0);
  // Out of range: nothing.
  EXPECT_TRUE(rivalMessage(runs, 5, o).empty());
}
