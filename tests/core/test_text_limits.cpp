// Bounded reading of untrusted text (core/text_limits.hpp): only regular files, a byte cap, JSON
// and YAML nesting limits checked before any recursion, YAML alias expansion bounded; and the
// readers built on them name the file.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <yaml-cpp/yaml.h>

#include <chrono>
#include <nlohmann/json.hpp>

#include "mfcalib/core/atomic_file.hpp"
#include "mfcalib/core/camera_io.hpp"
#include "mfcalib/core/capture.hpp"
#include "mfcalib/core/extrinsic_io.hpp"
#include "mfcalib/core/text_limits.hpp"
#include "temp_dir_fixture.hpp"

namespace fs = std::filesystem;
using namespace mfcalib;

namespace {

class TextLimitsTest : public test::TempDirTest {
 protected:
  TextLimitsTest() : TempDirTest("text_limits") {}
};

std::string nested(const std::string& open, const std::string& close, int depth, const std::string& inner = "") {
  std::string s;
  for (int i = 0; i < depth; ++i) s += open;
  s += inner;
  for (int i = 0; i < depth; ++i) s += close;
  return s;
}

/// A few hundred bytes of YAML whose `key` expands to 9^levels nodes.
std::string billionLaughs(const std::string& key, int levels = 10) {
  std::string s = "a0: &a0 [1, 2, 3, 4, 5, 6, 7, 8, 9]\n";
  for (int i = 1; i < levels; ++i) {
    s += "a" + std::to_string(i) + ": &a" + std::to_string(i) + " [";
    for (int k = 0; k < 9; ++k) s += (k ? ", *a" : "*a") + std::to_string(i - 1);
    s += "]\n";
  }
  return s + key + ": *a" + std::to_string(levels - 1) + "\n";
}

}  // namespace

TEST_F(TextLimitsTest, OnlyRegularFilesAreReadAndEverythingElseIsNamed) {
  const fs::path fifo = dir_ / "pipe.yaml", zero = dir_ / "zero.yaml", folder = dir_ / "folder.yaml",
                 loop = dir_ / "loop.yaml", dangling = dir_ / "dangling.yaml";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0644), 0);
  fs::create_symlink("/dev/zero", zero);
  fs::create_directory(folder);
  fs::create_symlink("loop.yaml", loop);
  fs::create_symlink("nothing-here", dangling);
  const auto read = [](const fs::path& f) { return readBoundedText(f, "camera intrinsics"); };
  expectOneLineError(fifo, "named pipe (FIFO)", read);  // no hang: never opened for a blocking read
  expectOneLineError(zero, "character device", read);  // no 4 GB read
  expectOneLineError(folder, "is a folder", read);
  expectOneLineError(loop, "symbolic link loop", read);
  expectOneLineError(dangling, "symbolic link to a file that does not exist", read);
  expectOneLineError(dir_ / "missing.yaml", "does not exist", read);
  // The readers built on it say the same.
  expectOneLineError(folder, "is a folder", [](const fs::path& f) { return readCameraFile(f); });
  expectOneLineError(fifo, "named pipe", [](const fs::path& f) { return readExtrinsicFile(f); });
  expectOneLineError(loop, "symbolic link loop", [](const fs::path& f) { return readCaptureManifest(f); });
  expectOneLineError(zero, "character device", [](const fs::path& f) { return readText(f); });
}

TEST_F(TextLimitsTest, TheByteCapHoldsAtTheLimit) {
  const fs::path f = write("big.yaml", std::string(1000, 'x'));
  EXPECT_EQ(readBoundedText(f, "x", 1000).size(), 1000u);
  expectOneLineError(f, "too large for a test", [](const fs::path& p) { return readBoundedText(p, "a test", 999); });
  EXPECT_EQ(regularFileSize(f, ""), 1000u);
}

TEST(TextLimits, JsonNestingIsCountedOutsideStringsAndStopsEarly) {
  EXPECT_EQ(jsonNestingDepth(R"({"a": [1, {"b": []}]})", 64), 4);
  EXPECT_EQ(jsonNestingDepth(R"({"a": "[[[[[[[[", "b": "\"[[[["})", 64), 1);
  EXPECT_EQ(jsonNestingDepth(nested("[", "]", 100000), 64), 65);
  EXPECT_EQ(jsonNestingDepth("", 64), 0);
}

TEST(TextLimits, DeepJsonIsRefusedBeforeAnyTreeIsBuilt) {
  const auto t0 = std::chrono::steady_clock::now();
  try {
    (void)parseJsonBounded(nested("[", "]", 1000000), "deep.json");
    ADD_FAILURE() << "accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("deep.json: JSON nested deeper than 64 levels"), std::string::npos) << e.what();
  }
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 1.0);
  EXPECT_EQ(parseJsonBounded(nested("[", "]", 64), "ok.json").dump(), nested("[", "]", 64));
  EXPECT_THROW((void)parseJsonBounded("{\"a\": ", "bad.json"), Error);
}

TEST(TextLimits, YamlAliasExpansionIsBoundedAndOrdinaryAliasesPass) {
  const auto t0 = std::chrono::steady_clock::now();
  try {
    (void)loadYamlBounded(billionLaughs("camera_matrix"), "laughs.yaml");
    ADD_FAILURE() << "accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("laughs.yaml: YAML expands to more than 1000000 nodes"), std::string::npos)
        << e.what();
  }
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 5.0);
  // An anchor used a few times is ordinary YAML.
  const YAML::Node n = loadYamlBounded("d: &d [0.1, 0.2]\nleft: *d\nright: *d\n", "ok.yaml");
  EXPECT_EQ(n["right"][1].as<double>(), 0.2);
  // The count is what a walk over the expanded tree visits, keys included: here 13 nodes (the map,
  // two keys, [1, 2] of 3, and [*a, *a] of 1 + 3 + 3).
  TextLimits small;
  small.max_nodes = 13;
  EXPECT_NO_THROW((void)loadYamlBounded("a: &a [1, 2]\nb: [*a, *a]\n", "thirteen.yaml", small));
  small.max_nodes = 12;
  EXPECT_THROW((void)loadYamlBounded("a: &a [1, 2]\nb: [*a, *a]\n", "thirteen.yaml", small), Error);
  // A node that contains an alias to itself would make every walk endless.
  try {
    (void)loadYamlBounded("a: &a [1, *a]\n", "cycle.yaml");
    ADD_FAILURE() << "accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("cycle.yaml: YAML alias refers to a node that contains it"), std::string::npos)
        << e.what();
  }
}

TEST(TextLimits, DeepYamlIsRefusedInFlowAndBlockStyle) {
  EXPECT_THROW((void)loadYamlBounded("a: " + nested("[", "]", 100000, "1") + "\n", "flow.yaml"), Error);
  EXPECT_THROW((void)loadYamlBounded("a: " + nested("{b: ", "}", 65, "1") + "\n", "flow_map.yaml"), Error);
  std::string block;  // 70 levels of indented maps
  for (int i = 0; i < 70; ++i) block += std::string(static_cast<std::size_t>(2 * i), ' ') + "k" + std::to_string(i) + ":\n";
  try {
    (void)loadYamlBounded(block, "block.yaml");
    ADD_FAILURE() << "accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("block.yaml: YAML nested deeper than 64 levels"), std::string::npos) << e.what();
  }
  // Brackets inside quotes and comments are text, not nesting.
  const std::string text = "a: '" + std::string(100, '[') + "'\nb: \"" + std::string(100, '{') + "\"  # " +
                           std::string(100, '[') + "\n";
  EXPECT_EQ(loadYamlBounded(text, "quoted.yaml")["a"].as<std::string>(), std::string(100, '['));
  EXPECT_THROW((void)loadYamlBounded("a: [unclosed\n", "syntax.yaml"), Error);
}

TEST_F(TextLimitsTest, ReadersRefuseDeepAndExpandingFilesByName) {
  expectOneLineError(write("camera.json", nested("[", "]", 30000)), "nested deeper",
                     [](const fs::path& f) { return readCameraFile(f); });
  expectOneLineError(write("initial.json", nested("{\"a\": ", "}", 30000, "1")), "nested deeper",
                     [](const fs::path& f) { return readExtrinsicFile(f); });
  expectOneLineError(write("camera.yaml", billionLaughs("camera_matrix")), "expands to more than",
                     [](const fs::path& f) { return readCameraFile(f); });
  expectOneLineError(write("extrinsic.yaml", billionLaughs("T_camera_lidar")), "expands to more than",
                     [](const fs::path& f) { return readExtrinsicFile(f); });
  expectOneLineError(write("capture.yaml", "cloud: c.pcd\ncamera: c.yaml\n" + billionLaughs("notes")),
                     "expands to more than", [](const fs::path& f) { return readCaptureManifest(f); });
}
