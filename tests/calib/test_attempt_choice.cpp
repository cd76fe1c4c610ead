// The choice between the search from the guess and the widened one (search/attempt_choice.hpp):
// figures from tuning member 80 (beam, Horizon, 10 deg / 30 cm off), whose search from the guess
// was accepted 6.2 deg / 52 cm off at 44.3 % matched while the widened one reached the truth at
// 58.5 %, and the cases around it.
#include <gtest/gtest.h>

#include "mfcalib/calib/search/attempt_choice.hpp"

using namespace mfcalib;
using namespace mfcalib::calib;

namespace {

PoseFit fit(double fraction, double cost) { return {true, {fraction, cost}}; }

}  // namespace

TEST(AttemptChoice, TheBetterFitOfTwoDistinctAcceptedPosesWins) {
  const RunChoiceOptions o;
  EXPECT_EQ(pickAttempt(fit(0.443, 0.371), fit(0.585, 0.265), true, 6.28, 53.4, o), AttemptPick::kSecond);
  EXPECT_EQ(pickAttempt(fit(0.585, 0.265), fit(0.443, 0.371), true, 6.28, 53.4, o), AttemptPick::kFirst);
  // About as many matched, one clearly tighter (the run choice's 1.5x): the tighter one.
  EXPECT_EQ(pickAttempt(fit(0.60, 0.40), fit(0.61, 0.20), true, 1.7, 43.0, o), AttemptPick::kSecond);
}

TEST(AttemptChoice, TwoDistinctPosesThatFitAboutAsWellAreAmbiguous) {
  const RunChoiceOptions o;
  EXPECT_EQ(pickAttempt(fit(0.60, 0.30), fit(0.61, 0.32), true, 1.0, 10.0, o), AttemptPick::kAmbiguous);
  // The widened search was refused at a pose that fits about as well: the accepted one is not sure.
  EXPECT_EQ(pickAttempt(fit(0.60, 0.30), fit(0.59, 0.31), false, 1.0, 10.0, o), AttemptPick::kAmbiguous);
}

TEST(AttemptChoice, AgreeingPosesAndPoorRivalsLeaveTheAcceptedResult) {
  const RunChoiceOptions o;
  // Within the ambiguity distances (0.3 deg / 3 cm) the two agree, whatever the fits say.
  EXPECT_EQ(pickAttempt(fit(0.40, 0.5), fit(0.80, 0.2), true, 0.1, 1.0, o), AttemptPick::kFirst);
  // A refused widened pose that fits clearly worse is no rival; an accepted one is not taken.
  EXPECT_EQ(pickAttempt(fit(0.70, 0.25), fit(0.45, 0.40), false, 3.0, 30.0, o), AttemptPick::kFirst);
  EXPECT_EQ(pickAttempt(fit(0.70, 0.25), fit(0.45, 0.40), true, 3.0, 30.0, o), AttemptPick::kFirst);
  // A pose that found too few matches to fit explains too little to rival.
  EXPECT_EQ(pickAttempt(fit(0.60, 0.30), PoseFit{}, false, 3.0, 30.0, o), AttemptPick::kFirst);
  // A refused pose is never taken, however well it fits.
  EXPECT_EQ(pickAttempt(fit(0.45, 0.40), fit(0.90, 0.10), false, 3.0, 30.0, o), AttemptPick::kAmbiguous);
}

TEST(AttemptChoice, TheCapIsReachedWithinHalfACentimetre) {
  const Isometry3d guess = Isometry3d::Identity();
  CoarseResult c;
  c.T_camera_lidar = guess;
  c.T_camera_lidar.translation() = Eigen::Vector3d(0.0, 0.196, 0.0);
  EXPECT_TRUE(coarseAtTranslationCap(c, guess, 0.2));
  c.T_camera_lidar.translation() = Eigen::Vector3d(0.1, 0.1, 0.1);  // 17.3 cm
  EXPECT_FALSE(coarseAtTranslationCap(c, guess, 0.2));
  EXPECT_TRUE(coarseAtTranslationCap(c, guess, 0.175));
}
