// Sweep expansion, sharding, record round trips and the Table-1 aggregation.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <set>

#include "mfcalib/core/error.hpp"
#include "validate/plan.hpp"
#include "validate/table.hpp"
#include "validate/trial.hpp"

using namespace mfcalib;
using namespace mfcalib::validate;

namespace {
ValidationPlan smallPlan() {
  ValidationPlan p;
  p.scenes = {"office", "street", "open"};
  p.trials = 4;
  p.ablation = true;
  p.beam_study = true;
  p.basin = true;
  p.time_sweep = true;
  return p;
}
}  // namespace

TEST(Plan, ExpandCountsAndSeeds) {
  const auto specs = expandPlan(smallPlan());
  // table 1 config + ablation 7 + beam 2 + basin 5 steps + time 5 steps, x 3 scenes x 4 trials.
  EXPECT_EQ(specs.size(), static_cast<size_t>((1 + 7 + 2 + 5 + 5) * 3 * 4));
  std::set<std::string> keys;
  for (const auto& s : specs) keys.insert(s.key());
  EXPECT_EQ(keys.size(), specs.size());  // every trial is distinct
  // Configurations of one study start from the same guesses; trials and scenes differ.
  std::map<std::string, std::uint64_t> seed_of;
  for (const auto& s : specs)
    if (s.study == "ablation") {
      const std::string k = s.scene + "#" + std::to_string(s.trial);
      if (seed_of.count(k)) {
        EXPECT_EQ(seed_of[k], s.seed);
      }
      seed_of[k] = s.seed;
    }
  std::set<std::uint64_t> distinct;
  for (const auto& [k, seed] : seed_of) distinct.insert(seed);
  EXPECT_EQ(distinct.size(), seed_of.size());
  // Deterministic.
  const auto again = expandPlan(smallPlan());
  for (size_t i = 0; i < specs.size(); ++i) EXPECT_EQ(specs[i].seed, again[i].seed);
}

TEST(Plan, ShardsPartitionTheSweep) {
  const auto all = expandPlan(smallPlan());
  std::multiset<std::string> merged;
  for (int i = 0; i < 7; ++i)
    for (const auto& s : selectShard(all, i, 7)) merged.insert(s.key());
  std::multiset<std::string> expected;
  for (const auto& s : all) expected.insert(s.key());
  EXPECT_EQ(merged, expected);
  EXPECT_EQ(parseShard("2/5"), std::make_pair(2, 5));
  EXPECT_THROW(parseShard("5/5"), Error);
  EXPECT_THROW(parseShard("a/b"), Error);
  EXPECT_THROW(selectShard(all, 0, 0), Error);
}

TEST(Plan, Configurations) {
  const ConfigSpec c = parseConfig("dc+int-nobeam");
  EXPECT_TRUE(c.depth_continuous);
  EXPECT_FALSE(c.depth_discontinuous);
  EXPECT_TRUE(c.intensity);
  EXPECT_FALSE(c.beam_correction);
  EXPECT_TRUE(parseConfig("all").beam_correction);
  EXPECT_THROW(parseConfig("everything"), Error);
  ValidationPlan p;
  EXPECT_THROW(p.check(), Error);  // no scenes
}

TEST(Plan, JsonRoundTripKeepsTheCalibratorConfig) {
  // `validate --config` puts its YAML into the plan so that shards and `merge` carry it.
  ValidationPlan p = smallPlan();
  p.calibrator_config = "lidar_edges:\n  spherical:\n    intensity:\n      incidence_compensation: false\n";
  const ValidationPlan q = planFromJson(planToJson(p), "plan.json");
  EXPECT_EQ(q.calibrator_config, p.calibrator_config);
  EXPECT_EQ(q.scenes, p.scenes);
  EXPECT_EQ(q.trials, p.trials);
  // A plan without options (the defaults) has no key, and one written before the key existed reads.
  const std::string plain = planToJson(smallPlan());
  EXPECT_EQ(plain.find("calibrator_config"), std::string::npos);
  EXPECT_TRUE(planFromJson(plain, "plan.json").calibrator_config.empty());
}

TEST(Records, JsonAndCsvRoundTrip) {
  TrialRecord r;
  r.spec.scene = "office";
  r.spec.config = "all";
  r.spec.seed = 0xdeadbeefcafeULL;
  r.ran = r.calibrator_converged = r.converged = true;
  r.rotation_deg = 0.0123;
  r.translation_cm = 0.456;
  r.delta = {0.01, -0.02, 0.003, 0.1, -0.2, 0.3};
  r.edge_points = {100, 200, 300};
  r.reason = "converged: pose change \"below\" threshold";
  // Of this process (parallel runs stay apart; the tests' main removes it at exit).
  const auto dir = std::filesystem::temp_directory_path() / ("mfcalib_test_records_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  {
    std::ofstream out(dir / "t.jsonl");
    out << toJsonLine(r) << "\n" << toJsonLine(r);
  }
  const auto back = readJsonLines(dir / "t.jsonl");
  ASSERT_EQ(back.size(), 2u);
  EXPECT_EQ(back[0].spec.seed, r.spec.seed);
  EXPECT_EQ(back[0].delta, r.delta);
  EXPECT_EQ(back[0].reason, r.reason);
  EXPECT_EQ(toCsvRow(back[1]), toCsvRow(r));
  {
    std::ofstream out(dir / "bad.jsonl");
    out << "{\"scene\": 3}\n";
  }
  try {
    readJsonLines(dir / "bad.jsonl");
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("bad.jsonl"), std::string::npos);
  }
}

TEST(Table, MeansOverConvergedRunsAndRates) {
  std::vector<TrialRecord> recs;
  auto add = [&](const std::string& scene, bool conv, double rot, double trans) {
    TrialRecord r;
    r.spec.scene = scene;
    r.spec.config = "all";
    r.converged = conv;
    r.rotation_deg = rot;
    r.translation_cm = trans;
    recs.push_back(r);
  };
  add("office", true, 0.1, 1.0);
  add("office", true, 0.3, 3.0);
  add("street", true, 0.2, 2.0);
  add("street", false, 9.0, 90.0);
  const ErrorTable t = makeTable(recs);
  ASSERT_NE(t.cell("all", "office"), nullptr);
  EXPECT_NEAR(t.cell("all", "office")->mean_rotation_deg, 0.2, 1e-12);
  EXPECT_NEAR(t.cell("all", "office")->mean_translation_cm, 2.0, 1e-12);
  EXPECT_DOUBLE_EQ(t.cell("all", "street")->rate(), 0.5);
  EXPECT_NEAR(t.average.at("all").mean_rotation_deg, 0.2, 1e-12);
  const std::string md = tableMarkdown(t);
  EXPECT_NE(md.find("0.200/2.00"), std::string::npos);
  EXPECT_NE(md.find("(1/2)"), std::string::npos);
}

// Trial log names: one file per trial of a plan (the basin's and the time sweep's trials share a
// scene, configuration and index), and a scene given as a path names its file, not a folder.
TEST(Records, TrialLogNamesAreUniqueAndFlat) {
  ValidationPlan plan;
  plan.scenes = {"office", "/tmp/some dir/street5.glb"};
  plan.trials = 2;
  plan.basin = true;
  plan.time_sweep = true;
  std::set<std::string> names;
  const auto trials = expandPlan(plan);
  std::size_t distinct = 0;
  std::set<std::string> keys;
  for (const auto& t : trials) {
    const std::string n = t.logFileName();
    EXPECT_EQ(n.find('/'), std::string::npos) << n;
    EXPECT_EQ(n.find(' '), std::string::npos) << n;
    EXPECT_EQ(n.substr(n.size() - 4), ".log");
    EXPECT_TRUE(n.rfind("office_", 0) == 0 || n.rfind("street5_", 0) == 0) << n;
    TrialSpec k = t;
    k.study.clear();  // studies share trials: the same trial runs once, under one name
    if (keys.insert(k.key() + "|" + std::to_string(k.seed)).second) ++distinct;
    names.insert(n);
  }
  EXPECT_EQ(names.size(), distinct);
  EXPECT_GT(distinct, 20u);
}
