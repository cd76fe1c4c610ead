// Population runs without simulating: the members' seeds (ranges, strings, the tuning range), the
// plan's expansion and its JSON, and the population report's counts, intervals, false accepts and
// coverage on hand-made records.
#include <gtest/gtest.h>

#include <algorithm>
#include <nlohmann/json.hpp>
#include <set>

#include "mfcalib/core/error.hpp"
#include "validate/plan.hpp"
#include "validate/population_report.hpp"

using namespace mfcalib;
using namespace mfcalib::validate;

namespace {

ValidationPlan populationPlan(const std::string& from, int members) {
  ValidationPlan p;
  p.trials = 3;
  p.population.members = members;
  p.population.seed_from = from;
  return p;
}

ExitCode codeOf(const PopulationPlan& p) {
  try {
    p.check();
  } catch (const Error& e) {
    return e.code();
  }
  return ExitCode::kOk;
}

}  // namespace

TEST(PopulationSeeds, RangesAndStrings) {
  PopulationPlan p;
  p.members = 4;
  p.seed_first = 2000;
  p.seed_last = 2010;
  p.check();
  EXPECT_EQ(p.seeds(), (std::vector<std::uint64_t>{2000, 2001, 2002, 2003}));
  EXPECT_EQ(p.seedSet(), "evaluation");
  EXPECT_EQ(p.seedSource(), "seeds 2000-2003");

  PopulationPlan s;
  s.members = 50;
  s.seed_from = "3f9c2ab";
  s.check();
  const auto seeds = s.seeds();
  EXPECT_EQ(std::set<std::uint64_t>(seeds.begin(), seeds.end()).size(), seeds.size());
  for (std::uint64_t v : seeds) EXPECT_FALSE(sim::isTuningSeed(v));
  EXPECT_EQ(seeds.front(), memberSeed(sim::seedFromString("3f9c2ab"), 0));
  EXPECT_EQ(s.seeds(), seeds);  // the same string, the same members
  s.seed_from = "3f9c2ac";
  EXPECT_NE(s.seeds().front(), seeds.front());
  EXPECT_EQ(s.seedSet(), "evaluation");
}

TEST(PopulationSeeds, TuningSeedsNeedATuningRun) {
  PopulationPlan p;
  p.members = 5;
  p.seed_first = 998;
  p.seed_last = 1002;  // 998-1000 are tuning seeds
  EXPECT_EQ(codeOf(p), ExitCode::kUsage);
  try {
    p.check();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("--tuning-run"), std::string::npos) << e.what();
  }
  p.tuning = true;
  EXPECT_EQ(codeOf(p), ExitCode::kOk);
  EXPECT_EQ(p.seedSet(), "tuning");
  p.seed_first = 1001;
  p.seed_last = 1005;
  EXPECT_EQ(p.seedSet(), "evaluation");  // a tuning run may still hold only evaluation seeds
}

TEST(PopulationSeeds, BadSourcesAreUsageErrors) {
  PopulationPlan p;
  p.members = 3;
  EXPECT_EQ(codeOf(p), ExitCode::kUsage);  // no source
  p.seed_first = 2000;
  p.seed_last = 2001;  // two seeds for three members
  EXPECT_EQ(codeOf(p), ExitCode::kUsage);
  p.seed_last = 2002;
  EXPECT_EQ(codeOf(p), ExitCode::kOk);
  p.seed_from = "x";  // two sources
  EXPECT_EQ(codeOf(p), ExitCode::kUsage);
  p.seed_from.clear();
  p.options.kinds = {"no-such-kind"};
  EXPECT_EQ(codeOf(p), ExitCode::kUsage);
  EXPECT_EQ(parseSeedRange("1001-1010"), std::make_pair(std::uint64_t{1001}, std::uint64_t{1010}));
  EXPECT_EQ(parseSeedRange("18446744073709551615-18446744073709551615").first, 18446744073709551615ull);
  for (const char* bad : {"", "5", "-5", "5-", "7-5", "0-3", "a-b", "1-2-3", "+1-2", "1-18446744073709551616"}) {
    try {
      parseSeedRange(bad);
      ADD_FAILURE() << bad;
    } catch (const Error& e) {
      EXPECT_EQ(e.code(), ExitCode::kUsage) << bad;
    }
  }
}

TEST(PopulationPlanTest, ExpandsMembersWithTheirOwnModelTimeAndStarts) {
  ValidationPlan plan = populationPlan("abc", 6);
  plan.population.options.lidar_models = {"avia", "spin32"};
  const auto specs = expandPlan(plan);
  ASSERT_EQ(specs.size(), 18u);
  const auto seeds = plan.population.seeds();
  for (size_t i = 0; i < specs.size(); ++i) {
    const TrialSpec& s = specs[i];
    const sim::PopulationMember m = sim::drawMember(plan.population.options, seeds[i / 3]);
    EXPECT_EQ(s.study, kPopulationStudy);
    EXPECT_EQ(s.member_seed, m.seed);
    EXPECT_EQ(s.kind, m.scene.kind);
    EXPECT_EQ(s.scene, m.scene.kind + "-" + std::to_string(m.seed));
    EXPECT_EQ(s.lidar_model, m.lidar_model);
    EXPECT_DOUBLE_EQ(s.integration_s, m.integration_time_s);
    EXPECT_EQ(s.trial, static_cast<int>(i % 3));
    const ErrorBounds b = convergedBounds(plan, s);
    EXPECT_DOUBLE_EQ(b.rotation_deg, m.lidar_model == "avia" ? 0.5 : 1.0);
    EXPECT_DOUBLE_EQ(b.translation_cm, m.lidar_model == "avia" ? 3.0 : 20.0);
  }
  // A member alone (its reproduction: a range of its one seed) gets the same starts.
  ValidationPlan alone = plan;
  alone.population.seed_from.clear();
  alone.population.members = 1;
  alone.population.seed_first = alone.population.seed_last = seeds[4];
  const auto one = expandPlan(alone);
  ASSERT_EQ(one.size(), 3u);
  for (int t = 0; t < 3; ++t) {
    EXPECT_EQ(one[static_cast<size_t>(t)].key(), specs[static_cast<size_t>(12 + t)].key());
    EXPECT_EQ(one[static_cast<size_t>(t)].seed, specs[static_cast<size_t>(12 + t)].seed);
  }
  // Studies other than the population need the bundled scenes.
  plan.beam_study = true;
  EXPECT_THROW(plan.check(), Error);
}

TEST(PopulationPlanTest, JsonRoundTripKeepsThePopulation) {
  ValidationPlan plan = populationPlan("deadbeef", 3);
  plan.scenes = {"office"};
  plan.population.options.kinds = {"lot", "office"};
  plan.population.options.integration = sim::IntegrationPolicy::kFixed;
  plan.population.options.fixed_integration_s = 2.5;
  plan.population.options.image_scale = 0.5;
  plan.population.livox_max_translation_cm = 2.0;
  const std::string text = planToJson(plan);
  EXPECT_EQ(nlohmann::json::parse(text).at("population").at("seed_set"), "evaluation");
  const ValidationPlan back = planFromJson(text, "plan.json");
  EXPECT_EQ(planToJson(back), text);
  const auto a = expandPlan(plan), b = expandPlan(back);
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) EXPECT_EQ(a[i].key(), b[i].key());
  // A plan without a population has no "population" key (older plan.json files read the same).
  ValidationPlan plain;
  plain.scenes = {"office"};
  EXPECT_FALSE(nlohmann::json::parse(planToJson(plain)).contains("population"));
}

TEST(PopulationPlanTest, MemberFieldsSurviveTheRecordFormats) {
  TrialRecord r;
  r.spec.study = kPopulationStudy;
  r.spec.scene = "lot-123456789012";
  r.spec.kind = "lot";
  r.spec.member_seed = 18446744073709551557ull;
  r.equally_good_runs = 2;
  r.equally_good_rotation_deg = 0.516;
  r.equally_good_translation_cm = {0.074, 6.299, 0.777};
  r.refine_shift = {0.187, 0.021, -0.016, -0.329, 3.422, 0.693};
  r.match_fraction = 0.62;
  r.residual_variance = 2.75;
  r.rms_px = 1.37;
  r.warnings = {"the pose was found only with the coarse stage widened", "a, \"quoted\" one"};
  const TrialRecord back = fromJsonLine(toJsonLine(r), "x", 1);
  EXPECT_EQ(back.spec.kind, "lot");
  EXPECT_EQ(back.spec.member_seed, r.spec.member_seed);
  EXPECT_EQ(back.equally_good_runs, 2);
  EXPECT_EQ(back.equally_good_rotation_deg, 0.516);
  EXPECT_EQ(back.equally_good_translation_cm, r.equally_good_translation_cm);
  EXPECT_EQ(back.refine_shift, r.refine_shift);
  EXPECT_EQ(back.match_fraction, 0.62);
  EXPECT_EQ(back.residual_variance, 2.75);
  EXPECT_EQ(back.rms_px, 1.37);
  EXPECT_EQ(back.warnings, r.warnings);
  EXPECT_NE(toCsvRow(r).find(",lot,18446744073709551557,"), std::string::npos) << toCsvRow(r);
}

namespace {

TrialRecord record(const std::string& kind, const std::string& model, std::uint64_t seed, bool accepted, double rot,
                   double trans, double sigma_scale = 1.0) {
  TrialRecord r;
  r.spec.study = kPopulationStudy;
  r.spec.kind = kind;
  r.spec.scene = kind + "-" + std::to_string(seed);
  r.spec.lidar_model = model;
  r.spec.member_seed = seed;
  r.ran = true;
  r.calibrator_converged = accepted;
  r.rotation_deg = rot;
  r.translation_cm = trans;
  r.delta = {rot, 0, 0, trans, 0, 0};
  r.sigma = {sigma_scale * rot, 0.01, 0.01, sigma_scale * trans, 0.1, 0.1};
  const double max_rot = model == "avia" ? 0.5 : 1.0, max_trans = model == "avia" ? 3.0 : 20.0;
  r.converged = accepted && rot <= max_rot && trans <= max_trans;
  return r;
}

}  // namespace

TEST(PopulationReport, CountsIntervalsFalseAcceptsAndCoverage) {
  ValidationPlan plan;
  plan.trials = 2;
  plan.population.members = 4;
  plan.population.seed_first = 5000;
  plan.population.seed_last = 5003;
  std::vector<TrialRecord> recs = {
      record("lot", "avia", 5000, true, 0.05, 0.5),         // converged, within target, covered
      record("lot", "avia", 5000, true, 0.2, 3.5, 0.05),    // a false accept (3.5 cm), 20 sigma off
      record("lot", "spin16", 5001, true, 0.8, 15.0),      // spinning: under its bound, beyond target
      record("lot", "spin16", 5001, false, 4.0, 40.0),     // refused
      record("office", "avia", 5002, true, 0.03, 0.4, 0.4),  // converged, 2.5 sigma: not covered
      record("office", "avia", 5002, true, 0.02, 0.3),
      record("office", "avia", 5003, false, 0.0, 0.0),
      record("office", "avia", 5003, true, 0.04, 0.6),
  };
  recs[6].ran = false;
  TrialRecord other = record("office", "avia", 1, true, 9.0, 90.0);
  other.spec.study = "table";  // not part of the population
  recs.push_back(other);
  const PopulationSummary s = summarizePopulation(recs, plan);
  EXPECT_EQ(s.seed_set, "evaluation");
  EXPECT_EQ(s.all.runs, 8);
  EXPECT_EQ(s.all.ran, 7);
  EXPECT_EQ(s.all.members, 4);
  EXPECT_EQ(s.all.accepted, 6);
  EXPECT_EQ(s.all.converged, 5);
  EXPECT_EQ(s.all.false_accepts, 1);
  EXPECT_EQ(s.all.within_target, 4);
  EXPECT_NEAR(s.all.converged_ci.lo, rateInterval(5, 8).lo, 1e-12);
  EXPECT_NEAR(s.all.converged_ci.hi, rateInterval(5, 8).hi, 1e-12);
  EXPECT_EQ(s.all.covered, 4);  // the false accept (20 sigma) and the 2.5-sigma run are not
  EXPECT_DOUBLE_EQ(s.all.translation_max_cm, 15.0);
  EXPECT_DOUBLE_EQ(s.all.rotation_median.value, quantile({0.05, 0.2, 0.8, 0.03, 0.02, 0.04}, 0.5).value);
  ASSERT_EQ(s.by_kind.size(), 2u);
  EXPECT_EQ(s.by_kind[0].name, "lot");
  EXPECT_EQ(s.by_kind[0].false_accepts, 1);
  EXPECT_EQ(s.by_kind[1].name, "office");
  EXPECT_EQ(s.by_kind[1].converged, 3);
  ASSERT_EQ(s.by_model.size(), 2u);
  EXPECT_EQ(s.by_model[1].name, "spin16");
  EXPECT_EQ(s.by_model[1].within_target, 0);
  EXPECT_EQ(s.by_model[1].converged, 1);
  ASSERT_EQ(s.false_accepts.size(), 1u);
  const std::string& cmd = s.false_accepts[0].command;
  EXPECT_NE(cmd.find("--population 1 --population-seeds 5000-5000"), std::string::npos) << cmd;
  EXPECT_NE(cmd.find("--trials 2"), std::string::npos) << cmd;
  EXPECT_NE(cmd.find("mfcalib scene --population-seed 5000"), std::string::npos) << cmd;
  const std::string md = populationMarkdown(s);
  EXPECT_NE(md.find("member 5000 (lot, avia"), std::string::npos);
  EXPECT_NE(md.find("| lot | 2 | 4 | 50 % ["), std::string::npos) << md;
  const nlohmann::json j = nlohmann::json::parse(populationJson(s));
  EXPECT_EQ(j.at("false_accepts").size(), 1u);
  EXPECT_EQ(j.at("all").at("covered_2sigma"), 4);
  const std::string csv = populationCsv(s);
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 1 + 1 + 2 + 2);
}

TEST(PopulationReport, WithinSigmaNeedsEveryAxis) {
  TrialRecord r;
  r.delta = {0.1, 0.0, 0.0, 1.0, 0.0, -0.5};
  r.sigma = {0.05, 0.01, 0.01, 0.5, 0.1, 0.25};
  EXPECT_TRUE(withinSigma(r, 2.0));
  r.delta[5] = -0.51;
  EXPECT_FALSE(withinSigma(r, 2.0));
  r.sigma = {};
  r.delta = {};
  EXPECT_TRUE(withinSigma(r, 2.0));  // a zero sigma covers only a zero error
  r.delta[1] = 1e-9;
  EXPECT_FALSE(withinSigma(r, 2.0));
}
