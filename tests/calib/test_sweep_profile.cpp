// The verdict profile chosen from the captures (search/sweep_profile.hpp): one sweep of a spinning
// LiDAR gets the single-sweep profile, anything else the default bounds; an explicit choice wins,
// and so does every option the configuration sets.
#include <gtest/gtest.h>

#include "mfcalib/calib/io/config.hpp"
#include "mfcalib/calib/search/sweep_profile.hpp"
#include "mfcalib/core/capture.hpp"
#include "mfcalib/core/error.hpp"

namespace mfcalib::calib {
namespace {

Capture capture(const std::string& model, std::optional<double> seconds, std::size_t points = 1000, bool ring = false) {
  Capture c;
  c.manifest.dir = "/data/" + (model.empty() ? std::string("nomodel") : model);
  c.manifest.lidar_model = model;
  c.manifest.integration_time_s = seconds;
  c.points_in_file = points;
  c.cloud.points.assign(points, Eigen::Vector3f(5.0f, 0.0f, 0.0f));
  if (ring) c.cloud.addField("ring", FieldType::kU16);
  return c;
}

VerdictProfileChoice choose(const std::vector<Capture>& cs, VerdictProfile forced = VerdictProfile::kAuto) {
  VerdictProfileOptions o;
  o.choice = forced;
  return chooseVerdictProfile(cs, o, "ring");
}

TEST(SweepProfile, OneSweepOfASpinningLidarIsASingleSweep) {
  const VerdictProfileChoice c = choose({capture("spin64", 0.1)});
  EXPECT_EQ(c.profile, VerdictProfile::kSingleSweep);
  EXPECT_TRUE(c.automatic);
  EXPECT_NEAR(c.revolutions, 1.0, 1e-12);
  EXPECT_NE(c.reason.find("0.1 s at 10 Hz = 1.00 revolutions"), std::string::npos) << c.reason;
}

TEST(SweepProfile, LivoxAccumulationsAndLongSpinsKeepTheDefaultBounds) {
  const VerdictProfileChoice livox = choose({capture("avia", 30.0)});
  EXPECT_EQ(livox.profile, VerdictProfile::kAccumulated);
  EXPECT_NE(livox.reason.find("not a spinning one"), std::string::npos) << livox.reason;
  EXPECT_EQ(choose({capture("avia", 0.1)}).profile, VerdictProfile::kAccumulated);  // a short Livox is no sweep
  const VerdictProfileChoice two = choose({capture("spin32", 0.2)});
  EXPECT_EQ(two.profile, VerdictProfile::kAccumulated);
  EXPECT_NEAR(two.revolutions, 2.0, 1e-12);
  EXPECT_NE(two.reason.find("more than 1.5"), std::string::npos) << two.reason;
}

TEST(SweepProfile, SeveralSweepsTogetherAreNoSingleSweep) {
  const VerdictProfileChoice c = choose({capture("spin64", 0.1), capture("spin64", 0.1), capture("spin64", 0.1)});
  EXPECT_EQ(c.profile, VerdictProfile::kAccumulated);
  EXPECT_NEAR(c.revolutions, 3.0, 1e-12);
  EXPECT_NE(c.reason.find("3 captures together span 3.00 revolutions"), std::string::npos) << c.reason;
  // A spinning sweep beside a Livox capture: not every capture is a sweep.
  EXPECT_EQ(choose({capture("spin64", 0.1), capture("avia", 30.0)}).profile, VerdictProfile::kAccumulated);
}

// Without an integration time the cloud's size tells: spin64 fires 1,152,000 points/s at 10 Hz.
TEST(SweepProfile, WithoutAnIntegrationTimeThePointCountTells) {
  const VerdictProfileChoice one = choose({capture("spin64", std::nullopt, 110000)});
  EXPECT_EQ(one.profile, VerdictProfile::kSingleSweep);
  EXPECT_NEAR(one.revolutions, 110000.0 / 115200.0, 1e-9);
  EXPECT_EQ(choose({capture("spin64", std::nullopt, 1200000)}).profile, VerdictProfile::kAccumulated);
}

// No model (or a custom beam): a ring field says spinning, the usual 10 Hz is assumed, and without
// an integration time nothing is known, so the default bounds stay.
TEST(SweepProfile, ARingFieldSaysSpinningWhenTheModelDoesNot) {
  EXPECT_EQ(choose({capture("", 0.1, 1000, true)}).profile, VerdictProfile::kSingleSweep);
  EXPECT_EQ(choose({capture("custom", 0.1, 1000, true)}).profile, VerdictProfile::kSingleSweep);
  EXPECT_EQ(choose({capture("custom", 0.1, 1000, false)}).profile, VerdictProfile::kAccumulated);
  const VerdictProfileChoice unknown = choose({capture("", std::nullopt, 1000, true)});
  EXPECT_EQ(unknown.profile, VerdictProfile::kAccumulated);
  EXPECT_LT(unknown.revolutions, 0.0);
  EXPECT_NE(unknown.reason.find("integration time is not known"), std::string::npos) << unknown.reason;
  // A ring field does not turn a Livox into a spinning LiDAR.
  EXPECT_EQ(choose({capture("avia", 0.1, 1000, true)}).profile, VerdictProfile::kAccumulated);
}

TEST(SweepProfile, AnExplicitChoiceWins) {
  const VerdictProfileChoice a = choose({capture("spin64", 0.1)}, VerdictProfile::kAccumulated);
  EXPECT_EQ(a.profile, VerdictProfile::kAccumulated);
  EXPECT_FALSE(a.automatic);
  const VerdictProfileChoice s = choose({capture("avia", 30.0)}, VerdictProfile::kSingleSweep);
  EXPECT_EQ(s.profile, VerdictProfile::kSingleSweep);
  EXPECT_FALSE(s.automatic);
  EXPECT_NE(s.reason.find("verdict_profile.choice"), std::string::npos);
}

TEST(SweepProfile, TheProfileChangesOnlyDefaults) {
  CalibratorOptions o;
  applySingleSweepProfile(&o);
  EXPECT_EQ(o.fine.min_matches, 40u);
  EXPECT_EQ(o.verdict.weak_sigma_translation_cm, CalibratorOptions{}.verdict.weak_sigma_translation_cm);
  EXPECT_EQ(o.choice.ambiguity_rotation_deg, 0.5);
  EXPECT_EQ(o.choice.ambiguity_translation_cm, 10.0);
  // A sweep's 1-sigma bounds: half its within-target bound (0.5 deg / 10 cm), a quarter of its
  // false-accept bound (1 deg / 20 cm).
  EXPECT_EQ(o.verdict.max_sigma_rotation_deg, 0.25);
  EXPECT_EQ(o.verdict.max_sigma_translation_cm, 5.0);
  EXPECT_EQ(o.verdict.min_match_fraction, CalibratorOptions{}.verdict.min_match_fraction);
  EXPECT_NO_THROW(o.verdict.check());
  EXPECT_EQ(o.verdict.edge_bias.region_shift_px, 1.5);
  EXPECT_EQ(o.verdict.edge_bias.type_shift_px, CalibratorOptions{}.verdict.edge_bias.type_shift_px);
  // A sweep's search stays within half the accumulated profile's divergence bounds.
  EXPECT_EQ(o.fine.max_jump_rotation_deg, 15.0);
  EXPECT_EQ(o.fine.max_jump_translation_cm, 30.0);
  EXPECT_EQ(CalibratorOptions{}.fine.max_jump_rotation_deg, 30.0);
  EXPECT_EQ(CalibratorOptions{}.fine.max_jump_translation_cm, 60.0);

  CalibratorOptions set;
  applyConfigText("verdict: {min_match_fraction: 0.35, weak_sigma_translation_cm: 1.5}\nfine: {max_jump_translation_cm: 45}",
                  "t.yaml", &set);
  applySingleSweepProfile(&set);
  EXPECT_EQ(set.verdict.min_match_fraction, 0.35);
  EXPECT_EQ(set.verdict.weak_sigma_translation_cm, 1.5);
  // A weak bound the configuration sets was set against the default bounds: they stay.
  EXPECT_EQ(set.verdict.max_sigma_translation_cm, CalibratorOptions{}.verdict.max_sigma_translation_cm);
  EXPECT_EQ(set.verdict.max_sigma_rotation_deg, CalibratorOptions{}.verdict.max_sigma_rotation_deg);
  EXPECT_NO_THROW(set.verdict.check());
  EXPECT_EQ(set.fine.max_jump_translation_cm, 45.0);
  EXPECT_EQ(set.fine.max_jump_rotation_deg, 15.0);
  EXPECT_EQ(set.fine.min_matches, 40u);
}

TEST(SweepProfile, ApplyingAProfileIsTheSingleSweepValuesOrNothing) {
  CalibratorOptions accumulated, single, alone;
  applyVerdictProfile(VerdictProfile::kAccumulated, &accumulated);
  EXPECT_EQ(accumulated.fine.min_matches, CalibratorOptions{}.fine.min_matches);
  EXPECT_EQ(accumulated.verdict.max_sigma_translation_cm, CalibratorOptions{}.verdict.max_sigma_translation_cm);
  EXPECT_EQ(accumulated.verdict.edge_bias.region_shift_px, CalibratorOptions{}.verdict.edge_bias.region_shift_px);
  applyVerdictProfile(VerdictProfile::kSingleSweep, &single);
  applySingleSweepProfile(&alone);
  EXPECT_EQ(single.fine.min_matches, alone.fine.min_matches);
  EXPECT_EQ(single.verdict.max_sigma_translation_cm, alone.verdict.max_sigma_translation_cm);
  EXPECT_EQ(single.verdict.edge_bias.region_shift_px, alone.verdict.edge_bias.region_shift_px);
  EXPECT_EQ(single.choice.ambiguity_translation_cm, alone.choice.ambiguity_translation_cm);
  EXPECT_EQ(single.fine.min_matches, 40u);
}

TEST(SweepProfile, ConfigurationKeys) {
  PipelineOptions o;
  applyConfigText("verdict_profile: {choice: single_sweep, single_sweep_max_revolutions: 2.5}", "t.yaml", &o);
  EXPECT_EQ(o.verdict_profile.choice, VerdictProfile::kSingleSweep);
  EXPECT_EQ(o.verdict_profile.single_sweep_max_revolutions, 2.5);
  EXPECT_THROW(applyConfigText("verdict_profile: {choice: sometimes}", "t.yaml", &o), Error);
  EXPECT_THROW(applyConfigText("verdict_profile: {single_sweep_max_revolutions: 0}", "t.yaml", &o), Error);
}

}  // namespace
}  // namespace mfcalib::calib
