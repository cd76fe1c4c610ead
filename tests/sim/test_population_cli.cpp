// `mfcalib scene --population-seed` and `mfcalib simulate --population-seed`: a failing trial can be
// rebuilt from its seed alone. The JSON printed is the library's member, the scene written is the
// member's, a member JSON gives the same member back, and the simulated capture is the member's.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>

#include "mfcalib/core/camera_io.hpp"
#include "mfcalib/sim/scene_population.hpp"
#include "hardening/cli_run.hpp"

namespace fs = std::filesystem;
using namespace mfcalib;
using namespace mfcalib::sim;

namespace {

using CliRun = mfcalib::test::CliResult;

// The shared runner for long runs (tests/hardening/cli_run.hpp).
CliRun runCli(const std::string& args, const fs::path& dir) { return mfcalib::test::runLongMfcalib(args, dir); }

}  // namespace

TEST(PopulationCli, SceneWritesTheMembersParametersAndScene) {
  const fs::path dir = fs::temp_directory_path() / ("mfcalib_population_cli_" + std::to_string(::getpid()));
  const PopulationMember m = drawMember(PopulationOptions{}, 5);
  const CliRun r = runCli("scene --population-seed 5 -o '" + (dir / "m.glb").string() + "'", dir);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.out, m.toJson());  // stdout is the JSON alone (the file line goes to stderr)
  const std::string glb = mfcalib::readText(dir / "m.glb");
  const std::vector<std::uint8_t> expected = encodeGlb(generateMember(m));
  EXPECT_TRUE(std::vector<std::uint8_t>(glb.begin(), glb.end()) == expected);
  // The JSON back in: the same member.
  std::ofstream(dir / "m.json") << r.out;
  const CliRun again = runCli("scene --member-json '" + (dir / "m.json").string() + "'", dir / "again");
  ASSERT_EQ(again.code, 0) << again.err;
  EXPECT_EQ(again.out, m.toJson());
  // A string names the seedFromString member.
  const CliRun text = runCli("scene --population-string 3f9c2ab", dir / "text");
  EXPECT_EQ(text.out, drawMember(PopulationOptions{}, seedFromString("3f9c2ab")).toJson());
  // What the member sets itself cannot be given too: one line, usage exit code.
  const CliRun bad = runCli("scene --population-seed 5 --seed 3", dir / "bad");
  EXPECT_EQ(bad.code, 2);
  EXPECT_NE(bad.err.find("--seed is set by the population member"), std::string::npos) << bad.err;
  fs::remove_all(dir);
}

TEST(PopulationCli, SimulateWritesTheMembersCapture) {
  const fs::path dir = fs::temp_directory_path() / ("mfcalib_population_sim_" + std::to_string(::getpid()));
  const std::string pop = "--population-kinds low_texture --population-models spin16 --population-image-scale 0.25";
  const CliRun r = runCli("-q simulate " + pop + " --population-seed 11 -o '" + (dir / "cap").string() +
                            "' --sub-rays 4 --edge-sub-rays 0 --spp 1",
                        dir);
  ASSERT_EQ(r.code, 0) << r.err;
  PopulationOptions o;
  o.kinds = {"low_texture"};
  o.lidar_models = {"spin16"};
  o.image_scale = 0.25;
  const PopulationMember m = drawMember(o, 11);
  EXPECT_EQ(mfcalib::readText(dir / "cap" / "member.json"), m.toJson());
  const std::string glb = mfcalib::readText(dir / "cap" / "scene.glb");
  const std::vector<std::uint8_t> expected = encodeGlb(generateMember(m));
  EXPECT_TRUE(std::vector<std::uint8_t>(glb.begin(), glb.end()) == expected);
  const CameraModel cam = readCameraFile(dir / "cap" / "camera.yaml").camera;
  EXPECT_EQ(cam.width, m.scene.rig.image_width);
  EXPECT_NEAR(cam.fx, m.focal_px, 1e-9 * m.focal_px);
  EXPECT_EQ(distortionModelName(cam.model), m.distortion);
  EXPECT_NE(mfcalib::readText(dir / "cap" / "capture.yaml").find("spin16"), std::string::npos);
  const CliRun bad = runCli("simulate --population-seed 11 --lidar avia -o '" + (dir / "bad").string() + "'", dir / "b");
  EXPECT_EQ(bad.code, 2);
  fs::remove_all(dir);
}
