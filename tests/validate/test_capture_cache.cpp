// The validation suite's capture cache: a capture is reused for the same scene and settings, and
// simulated again when the scene file under the same name has changed (a regenerated bundled scene
// must not be judged by its old capture).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <unistd.h>

#include "mfcalib/core/error.hpp"
#include "validate/runner.hpp"

namespace fs = std::filesystem;
using namespace mfcalib;

namespace {

validate::RunnerOptions tinyRun(const fs::path& dir, std::vector<std::string>* events) {
  validate::RunnerOptions o;
  o.scenes_dir = dir;
  o.cache_dir = dir / "cache";
  o.sim.sub_rays = 2;
  o.sim.edge_sub_rays = 0;
  o.sim.camera_width = 64;
  o.sim.camera_height = 48;
  o.sim.samples_per_pixel = 1;
  o.progress = [events](const std::string& line) { events->push_back(line); };
  return o;
}

bool said(const std::vector<std::string>& events, const std::string& what) {
  for (const auto& e : events)
    if (e.find(what) != std::string::npos) return true;
  return false;
}

std::string bytes(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

}  // namespace

TEST(CaptureCache, ReusedForTheSameSceneAndSimulatedAgainWhenTheSceneChanged) {
  const fs::path dir = fs::temp_directory_path() / ("mfcalib_capture_cache_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const fs::path scenes = fs::path(MFCALIB_SOURCE_DIR) / "scenes";
  fs::copy_file(scenes / "office.glb", dir / "room.glb");

  std::vector<std::string> events;
  const auto o = tinyRun(dir, &events);
  const fs::path first = validate::ensureCapture("room", "avia", 0.05, o);
  ASSERT_TRUE(fs::exists(first / "capture.yaml"));
  EXPECT_TRUE(said(events, "simulating"));
  const std::string cloud_office = bytes(first / "cloud.pcd");

  events.clear();
  EXPECT_EQ(validate::ensureCapture("room", "avia", 0.05, o), first);
  EXPECT_TRUE(said(events, "reusing capture")) << "the same scene was simulated again";
  EXPECT_FALSE(said(events, "simulating"));

  // Another scene under the same name: same folder name, but simulated again from the new bytes.
  fs::copy_file(scenes / "lab.glb", dir / "room.glb", fs::copy_options::overwrite_existing);
  events.clear();
  const fs::path second = validate::ensureCapture("room", "avia", 0.05, o);
  EXPECT_EQ(second, first);
  EXPECT_TRUE(said(events, "another version of the scene")) << "a changed scene reused its old capture";
  EXPECT_TRUE(said(events, "simulating"));
  EXPECT_NE(bytes(second / "cloud.pcd"), cloud_office);
  fs::remove_all(dir);
}
