// `mfcalib validate --population`: the seed sources and their refusals (usage errors, one line), and
// a tiny population (two single sweeps of a 16-ring LiDAR at a quarter image size) whose report
// says which seed set it used, is the same whether run whole or as shards merged, and whose member
// alone (the reproduction command's range of one seed) gets the same records.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>

#include "validate/trial.hpp"
#include "hardening/cli_run.hpp"

namespace fs = std::filesystem;

namespace {

using CliRun = mfcalib::test::CliResult;

// The shared runner for long runs (tests/hardening/cli_run.hpp).
CliRun runCli(const std::string& args, const fs::path& dir) { return mfcalib::test::runLongMfcalib(args, dir); }

fs::path tempDir(const std::string& name) {
  return fs::temp_directory_path() / ("mfcalib_" + name + "_" + std::to_string(::getpid()));
}

}  // namespace

TEST(PopulationCli, SeedSourcesAndTheirRefusals) {
  const fs::path dir = tempDir("population_usage");
  struct Case {
    std::string args, says;
  };
  const Case cases[] = {
      {"--population 3 --population-seeds 5-7", "--tuning-run"},
      {"--population 3 --population-seeds 999-1001", "tuning seeds"},
      {"--population 3 --population-seeds 2000-2001", "fewer than 3 seeds"},
      {"--population 3", "one seed source"},
      {"--population 3 --population-seeds 2000-2009 --population-seed-from abc", "one seed source"},
      {"--population-seeds 2000-2009", "need --population N"},
      {"--population 3 --population-seeds 9-2", "A-B"},
      {"--population 3 --population-seed-from abc --lidar-model avia", "--population-models"},
      {"--population 3 --population-seed-from abc --time 2", "--population-integration"},
      {"--population 3 --population-seed-from abc --beam", "population run has no"},
      {"--population 3 --population-seed-from abc --population-kinds nosuch", "nosuch"},
  };
  for (const Case& c : cases) {
    const CliRun r = runCli("validate " + c.args + " -o '" + (dir / "out").string() + "'", dir);
    EXPECT_EQ(r.code, 2) << c.args << "\n" << r.err;
    EXPECT_NE(r.err.find(c.says), std::string::npos) << c.args << "\n" << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << c.args << "\n" << r.err;
    EXPECT_FALSE(fs::exists(dir / "out" / "report.md")) << c.args;
  }
  fs::remove_all(dir);
}

TEST(PopulationCli, ReportShardsAndAMemberAlone) {
  const fs::path dir = tempDir("population_run");
  const std::string pop = " --population-models spin16 --population-image-scale 0.25 --trials 2 --sub-rays 4 "
                          "--edge-sub-rays 0 --spp 1 --cache '" + (dir / "cache").string() + "'";
  const std::string from = " --population 2 --population-seed-from gate-test" + pop;
  const CliRun whole = runCli("-q validate" + from + " -o '" + (dir / "whole").string() + "'", dir);
  ASSERT_EQ(whole.code, 0) << whole.err;
  const nlohmann::json j = nlohmann::json::parse(mfcalib::readText(dir / "whole" / "population.json"));
  EXPECT_EQ(j.at("seed_set"), "evaluation");
  EXPECT_EQ(j.at("seed_source"), "seeds drawn from 'gate-test'");
  EXPECT_EQ(j.at("all").at("runs"), 4);
  EXPECT_EQ(j.at("all").at("members"), 2);
  EXPECT_EQ(j.at("by_model").size(), 1u);
  EXPECT_EQ(j.at("by_model")[0].at("name"), "spin16");
  const std::string md = mfcalib::readText(dir / "whole" / "report.md");
  EXPECT_NE(md.find("## Population (evaluation seeds)"), std::string::npos) << md;
  EXPECT_NE(mfcalib::readText(dir / "whole" / "population.csv").find("model,spin16,2,4,"), std::string::npos);
  EXPECT_TRUE(nlohmann::json::parse(mfcalib::readText(dir / "whole" / "plan.json")).contains("population"));
  const auto records = mfcalib::validate::readJsonLines(dir / "whole" / "trials.jsonl");
  ASSERT_EQ(records.size(), 4u);
  for (const auto& r : records) {
    EXPECT_TRUE(r.ran) << r.reason;
    EXPECT_EQ(r.spec.study, "population");
    EXPECT_EQ(r.spec.lidar_model, "spin16");
    EXPECT_NEAR(r.spec.integration_s, 0.1, 1e-12);  // one sweep at 10 Hz
    // Judged as `mfcalib calibrate` judges one sweep of a spinning LiDAR.
    EXPECT_EQ(r.verdict_profile, "single_sweep");
    EXPECT_EQ(r.spec.scene, r.spec.kind + "-" + std::to_string(r.spec.member_seed));
  }

  // Shards merged: the same report files.
  for (int i = 0; i < 2; ++i) {
    const CliRun s = runCli("-q validate" + from + " --shard " + std::to_string(i) + "/2 -o '" +
                                (dir / ("shard" + std::to_string(i))).string() + "'",
                            dir);
    ASSERT_EQ(s.code, 0) << s.err;
  }
  const CliRun merged = runCli("-q merge -o '" + (dir / "merged").string() + "' '" + (dir / "shard0").string() + "' '" +
                                   (dir / "shard1").string() + "'",
                               dir);
  ASSERT_EQ(merged.code, 0) << merged.err;
  for (const char* f : {"population.md", "population.json", "population.csv"})  // (trials.csv holds times)
    EXPECT_EQ(mfcalib::readText(dir / "merged" / f), mfcalib::readText(dir / "whole" / f)) << f;

  // The second member alone, as its reproduction command runs it: the same records.
  const std::uint64_t seed = records[2].spec.member_seed;
  const std::string s = std::to_string(seed);
  const CliRun alone = runCli("-q validate --population 1 --population-seeds " + s + "-" + s + pop + " -o '" +
                                  (dir / "alone").string() + "'",
                              dir);
  ASSERT_EQ(alone.code, 0) << alone.err;
  const auto one = mfcalib::validate::readJsonLines(dir / "alone" / "trials.jsonl");
  ASSERT_EQ(one.size(), 2u);
  for (size_t t = 0; t < 2; ++t) {
    EXPECT_EQ(one[t].spec.key(), records[2 + t].spec.key());
    EXPECT_EQ(one[t].spec.seed, records[2 + t].spec.seed);
    EXPECT_EQ(one[t].rotation_deg, records[2 + t].rotation_deg);
    EXPECT_EQ(one[t].translation_cm, records[2 + t].translation_cm);
  }

  // A tuning run says so.
  const CliRun tuning = runCli("-q validate --population 1 --population-seeds 7-7 --tuning-run" + pop + " -o '" +
                                   (dir / "tuning").string() + "'",
                               dir);
  ASSERT_EQ(tuning.code, 0) << tuning.err;
  EXPECT_EQ(nlohmann::json::parse(mfcalib::readText(dir / "tuning" / "population.json")).at("seed_set"), "tuning");
  EXPECT_NE(mfcalib::readText(dir / "tuning" / "report.md").find("## Population (tuning seeds)"), std::string::npos);
  fs::remove_all(dir);
}

// A capture folder given to `validate` is recorded with its own LiDAR model (its manifest's), not
// the plan's --lidar-model (avia by default), which says only what to simulate.
TEST(PopulationCli, ACaptureFolderIsRecordedWithItsOwnLidarModel) {
  const fs::path dir = tempDir("validate_capture_folder");
  const fs::path cap = dir / "spin16-street";
  const CliRun sim = runCli("simulate " + std::string(MFCALIB_SOURCE_DIR) + "/scenes/street.glb -q -o '" + cap.string() +
                                "' --lidar spin16 --time 0.1 --sub-rays 4 --edge-sub-rays 4 --width 320 --height 256 --spp 1",
                            dir);
  ASSERT_EQ(sim.code, 0) << sim.err;
  const CliRun r = runCli("validate '" + cap.string() + "' --trials 2 -q -o '" + (dir / "out").string() + "'", dir);
  ASSERT_EQ(r.code, 0) << r.err;
  std::ifstream in(dir / "out" / "trials.jsonl");
  int lines = 0;
  for (std::string line; std::getline(in, line);) {
    ++lines;
    EXPECT_EQ(nlohmann::json::parse(line).at("lidar_model"), "spin16") << line;
  }
  EXPECT_EQ(lines, 2);
  fs::remove_all(dir);
}

// Two scene files of one name in different folders would share a cache folder (named by the
// file's stem), and one would be judged on the other's capture: refused before anything runs.
TEST(PopulationCli, TwoScenesOfOneFileNameAreRefused) {
  const fs::path dir = tempDir("validate_same_stem");
  for (const char* sub : {"a", "b"}) {
    fs::create_directories(dir / sub);
    fs::copy_file(fs::path(MFCALIB_SOURCE_DIR) / "scenes" / "street.glb", dir / sub / "street.glb",
                  fs::copy_options::overwrite_existing);
  }
  const CliRun r = runCli("validate '" + (dir / "a" / "street.glb").string() + "' '" + (dir / "b" / "street.glb").string() +
                              "' --trials 1 --time 0.1 -q -o '" + (dir / "out").string() + "'",
                          dir);
  EXPECT_EQ(r.code, 1) << r.err;
  EXPECT_NE(r.err.find("would share the cache folder"), std::string::npos) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_FALSE(fs::exists(dir / "out" / "trials.jsonl"));
  // One scene named twice (its bundled name and its path) is one capture, not a clash.
  const CliRun same = runCli("validate street '" + std::string(MFCALIB_SOURCE_DIR) + "/scenes/street.glb' --trials 1 --time 0.1 " +
                                 "--sub-rays 4 --edge-sub-rays 4 --width 320 --height 256 --spp 1 -q -o '" +
                                 (dir / "same").string() + "'",
                             dir);
  EXPECT_EQ(same.code, 0) << same.err;
  EXPECT_TRUE(fs::exists(dir / "same" / "trials.jsonl")) << same.err;
  fs::remove_all(dir);
}
