// `mfcalib bench` end to end in a small configuration (a second of lab, a small image): it must
// produce every figure it promises, each of them sane, in its JSON and in its table. Times are never
// bounded from above here (the machine is shared); they must only exist and be positive.
#include <gtest/gtest.h>

#include <unistd.h>

#include <nlohmann/json.hpp>
#include <set>
#include <string>

#include "hardening/cli_run.hpp"
#include "mfcalib/core/atomic_file.hpp"

namespace fs = std::filesystem;
using mfcalib::test::runMfcalib;

namespace {

const std::string kScenes = std::string(MFCALIB_SOURCE_DIR) + "/scenes";

/// This process's scratch folder (logs, the JSON), removed when the tests end.
fs::path scratch(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("mfcalib_test_bench_" + std::to_string(::getpid())) / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

class RemoveScratch : public ::testing::Environment {
 public:
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(fs::temp_directory_path() / ("mfcalib_test_bench_" + std::to_string(::getpid())), ec);
  }
};
const auto* const kRemoveScratch = ::testing::AddGlobalTestEnvironment(new RemoveScratch);

/// One run shared by the tests below: lab at 32 sub-rays with refinement, the camera at 640 x 512,
/// then the calibration of the capture.
struct BenchRun {
  mfcalib::test::CliResult cli;
  nlohmann::json json;
  fs::path dir;
};

const BenchRun& benchRun() {
  static const BenchRun run = [] {
    BenchRun r;
    r.dir = scratch("run");
    const fs::path json = r.dir / "bench.json";
    r.cli = runMfcalib("bench lab --scenes-dir " + kScenes +
                           " --time 1 --sub-rays 32 --edge-sub-rays 256 --probe-pulses 2048 --probe-seconds 0.05"
                           " --width 640 --height 512 --spp 2 --calibrate -q --json " + json.string(),
                       r.dir / "run", 600);
    if (r.cli.code == 0) r.json = nlohmann::json::parse(mfcalib::readText(json));
    return r;
  }();
  return run;
}

void expectPositive(const nlohmann::json& j, const std::string& key) {
  ASSERT_TRUE(j.contains(key)) << key << " missing in " << j.dump();
  EXPECT_GT(j[key].get<double>(), 0.0) << key;
}

TEST(Bench, RawEmbreeAndTheSimulatorOnTheSameScene) {
  const BenchRun& r = benchRun();
  ASSERT_EQ(r.cli.code, 0) << r.cli.err;
  ASSERT_EQ(r.json["scenes"].size(), 1u);
  const nlohmann::json& s = r.json["scenes"][0];
  EXPECT_EQ(fs::path(s["scene"].get<std::string>()).filename(), "lab.glb");
  EXPECT_GT(s["triangles"].get<double>(), 0.0);

  const nlohmann::json& e = s["embree"];
  for (const char* k : {"pulses", "rays", "single_rays_per_second", "packet16_rays_per_second",
                        "packet8_rays_per_second", "scene_intersect_rays_per_second"})
    expectPositive(e, k);
  // The probe traces the simulator's rays: per pulse the central ray, 32 sub-rays and 8 probes,
  // and for the pulses it refines (about a tenth in lab, as the simulator does) the edge sub-rays
  // of the cells their edge may cross (local refinement, the default: a part of the 256).
  EXPECT_EQ(e["first_pass_rays"].get<double>(), e["pulses"].get<double>() * (1 + 32 + 8));
  const double edge_rays = e["rays"].get<double>() - e["first_pass_rays"].get<double>();
  EXPECT_GT(edge_rays, 16 * e["pulses_refined"].get<double>());
  EXPECT_LT(edge_rays, 256 * e["pulses_refined"].get<double>());
  const double refined = e["pulses_refined"].get<double>() / e["pulses"].get<double>();
  EXPECT_GT(refined, 0.02);
  EXPECT_LT(refined, 0.3);
  EXPECT_GT(e["hit_fraction"].get<double>(), 0.5);  // lab is a closed room
  EXPECT_LE(e["hit_fraction"].get<double>(), 1.0);

  const nlohmann::json& m = s["simulator"];
  for (const char* k : {"pulses", "rays", "points", "pulses_refined", "lidar_wall_seconds", "pulses_per_second",
                        "rays_per_second", "wall_seconds", "peak_mb"})
    expectPositive(m, k);
  EXPECT_EQ(m["pulses"].get<double>(), 240000.0);  // 1 s of Avia
  EXPECT_GT(m["rays"].get<double>(), 33.0 * m["pulses"].get<double>());  // refinement adds rays
  EXPECT_GT(m["edge_rays_traced"].get<double>(), 16 * m["pulses_refined"].get<double>());
  EXPECT_LT(m["edge_rays_traced"].get<double>(), 256 * m["pulses_refined"].get<double>());
  const double fraction = m["fraction_of_packet_rate"].get<double>();
  EXPECT_GT(fraction, 0.0);
  EXPECT_LE(fraction, 1.5);
  // Against the mean of the probes before and after the simulation (the same rays twice).
  const nlohmann::json& after = s["embree_after"];
  for (const char* k : {"rays", "single_rays_per_second", "packet16_rays_per_second"}) expectPositive(after, k);
  EXPECT_EQ(after["rays"], e["rays"]);
  EXPECT_EQ(after["hit_fraction"], e["hit_fraction"]);
  const double mean =
      0.5 * (e["packet16_rays_per_second"].get<double>() + after["packet16_rays_per_second"].get<double>());
  EXPECT_NEAR(s["packet16_rays_per_second"].get<double>(), mean, 1e-6 * mean);
  EXPECT_NEAR(s["probe_drift"].get<double>(),
              after["packet16_rays_per_second"].get<double>() / e["packet16_rays_per_second"].get<double>(), 1e-9);
  EXPECT_NEAR(fraction, m["rays_per_second"].get<double>() / mean, 1e-9);
  // The trace stage alone is faster than the whole simulator.
  EXPECT_GT(m["trace_rays_per_second"].get<double>(), m["rays_per_second"].get<double>());

  std::set<std::string> stages;
  for (const nlohmann::json& st : m["stages"]) {
    stages.insert(st["stage"].get<std::string>());
    const double t = st.contains("seconds") ? st["seconds"].get<double>() : st["thread_seconds"].get<double>();
    EXPECT_GE(t, 0.0) << st.dump();
  }
  for (const char* k : {"pattern", "beam", "trace", "echo", "write cloud (streamed)", "camera"})
    EXPECT_EQ(stages.count(k), 1u) << k;
  for (const nlohmann::json& st : m["stages"]) {
    if (st["stage"] == "trace" || st["stage"] == "echo" || st["stage"] == "camera") {
      EXPECT_GT(st.contains("seconds") ? st["seconds"].get<double>() : st["thread_seconds"].get<double>(), 0.0)
          << st.dump();
    }
  }
  EXPECT_GT(r.json["threads"].get<int>(), 0);
  EXPECT_GE(r.json["load_average"].get<double>(), 0.0);
}

TEST(Bench, TheCalibrationOfTheCaptureStageByStage) {
  const BenchRun& r = benchRun();
  ASSERT_EQ(r.cli.code, 0) << r.cli.err;
  ASSERT_EQ(r.json["calibrations"].size(), 1u);
  const nlohmann::json& c = r.json["calibrations"][0];
  expectPositive(c, "points");
  expectPositive(c, "wall_seconds");
  expectPositive(c, "to_result_seconds");
  EXPECT_LT(c["to_result_seconds"].get<double>(), c["wall_seconds"].get<double>());  // the pictures come after
  expectPositive(c, "peak_mb");
  std::set<std::string> stages;
  double sum = 0.0;
  for (const nlohmann::json& st : c["stages"]) {
    stages.insert(st["stage"].get<std::string>());
    EXPECT_GE(st["seconds"].get<double>(), 0.0) << st.dump();
    sum += st["seconds"].get<double>();
    if (st.contains("peak_mb")) {
      EXPECT_GT(st["peak_mb"].get<double>(), 0.0) << st.dump();
    }
  }
  // The calibrator's own stage timings (result.json "timings"), and the bench's around them.
  for (const char* k : {"read capture", "lidar_edges", "image_edges", "coarse", "optimisation", "write result",
                        "pictures"})
    EXPECT_EQ(stages.count(k), 1u) << k << " in " << c["stages"].dump();
  EXPECT_LE(sum, 1.05 * c["wall_seconds"].get<double>() + 0.05);  // the stages do not overlap
  // The result against the capture's ground truth (its accuracy is the calibrator's tests' concern).
  EXPECT_TRUE(c["converged"].is_boolean());
  EXPECT_GE(c["rotation_error_deg"].get<double>(), 0.0);
  EXPECT_GE(c["translation_error_cm"].get<double>(), 0.0);
}

TEST(Bench, TheTableNamesTheFigures) {
  const BenchRun& r = benchRun();
  ASSERT_EQ(r.cli.code, 0) << r.cli.err;
  for (const char* k : {"packet16", "of packet16", "pulses/s", "before/after", "lab", "trace", "calibration of", "lidar_edges"})
    EXPECT_NE(r.cli.out.find(k), std::string::npos) << k << " not in\n" << r.cli.out;
}

TEST(Bench, AnUnknownSceneIsAUsageError) {
  const fs::path dir = scratch("bad");
  const auto cli = runMfcalib("bench no-such-scene --scenes-dir " + kScenes + " --time 0.1", dir / "run");
  EXPECT_EQ(cli.code, 2) << cli.err;
  ASSERT_EQ(cli.errLines().size(), 1u) << cli.err;
  EXPECT_NE(cli.err.find("no-such-scene"), std::string::npos) << cli.err;
}

TEST(Bench, RunsOnTheThreadsItIsGiven) {
  const fs::path dir = scratch("threads");
  const auto cli = runMfcalib("bench lab --scenes-dir " + kScenes +
                                  " --time 0.05 --no-camera --threads 1 --probe-pulses 256 --probe-seconds 0.01"
                                  " -q --json -",
                              dir / "run", 300);
  ASSERT_EQ(cli.code, 0) << cli.err;
  const nlohmann::json j = nlohmann::json::parse(cli.out);
  EXPECT_EQ(j["threads"].get<int>(), 1);
  EXPECT_GT(j["scenes"][0]["simulator"]["fraction_of_packet_rate"].get<double>(), 0.0);
}

TEST(Bench, CalibratingWithoutTheCameraIsAUsageError) {
  const fs::path dir = scratch("no-camera");
  const auto cli =
      runMfcalib("bench lab --scenes-dir " + kScenes + " --time 0.05 --no-camera --calibrate", dir / "run");
  EXPECT_EQ(cli.code, 2) << cli.err;
  EXPECT_NE(cli.err.find("camera"), std::string::npos) << cli.err;
}

}  // namespace
