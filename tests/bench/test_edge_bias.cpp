// bench_edge_bias (tools/bench/bench_edge_bias.cpp) on a thin-beam capture: one sub-ray per pulse
// and no range noise leave no beam to inflate an edge and no noise to move a plane, so at the
// ground truth the plane intersections and intensity edges must lie on the image edges, the depth
// jumps within the pulses' own spacing, and the pull of the residuals there must be nearly nothing.
// A tool that measures biases has to find none where there are none; its CSV and its contrast
// floor are checked against its own printout.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cstdlib>
#include <map>
#include <regex>
#include <sstream>
#include <string>

#include "hardening/cli_run.hpp"
#include "mfcalib/core/atomic_file.hpp"

namespace fs = std::filesystem;
using mfcalib::test::CliResult;
using mfcalib::test::runMfcalib;
using mfcalib::test::runProgram;

namespace {

const std::string kScenes = std::string(MFCALIB_SOURCE_DIR) + "/scenes";

fs::path scratchRoot() { return fs::temp_directory_path() / ("mfcalib_test_edge_bias_" + std::to_string(::getpid())); }

class RemoveScratch : public ::testing::Environment {
 public:
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(scratchRoot(), ec);
  }
};
const auto* const kRemoveScratch = ::testing::AddGlobalTestEnvironment(new RemoveScratch);

/// The office scene, 3 s of Avia with a thin beam (1 sub-ray, no range noise), a 640 x 512 image.
const fs::path& thinBeamCapture() {
  static const fs::path dir = [] {
    const fs::path d = scratchRoot() / "office";
    fs::create_directories(scratchRoot());
    const CliResult r = runMfcalib("simulate " + kScenes + "/office.glb -q -o " + d.string() +
                                       " --time 3 --sub-rays 1 --edge-sub-rays 1 --range-noise 0 --spp 4 --width 640 --height 512",
                                   scratchRoot() / "simulate", 300);
    EXPECT_EQ(r.code, 0) << r.err;
    return d;
  }();
  return dir;
}

/// bench_edge_bias ARGS with the environment variable `env` set to `value` (none when empty).
CliResult runTool(const std::vector<std::string>& args, const std::string& env = "", const std::string& value = "") {
  fs::create_directories(scratchRoot());
  if (!env.empty()) ::setenv(env.c_str(), value.c_str(), 1);
  mfcalib::test::RunLimits limits;
  limits.timeout_s = 300;
  const CliResult r = runProgram(MFCALIB_BENCH_EDGE_BIAS, args, scratchRoot() / "tool", limits);
  if (!env.empty()) ::unsetenv(env.c_str());
  return r;
}

struct TypeLine {
  int matches = 0;
  double shift_x = 0.0, shift_y = 0.0;
};

/// The per-type lines of one section ("beam correction off" or "ON") of the printout.
std::map<std::string, TypeLine> typeLines(const std::string& out, const std::string& section) {
  std::map<std::string, TypeLine> lines;
  const std::size_t begin = out.find("beam correction " + section);
  if (begin == std::string::npos) return lines;
  std::istringstream s(out.substr(begin));
  std::string line;
  std::getline(s, line);  // the section's title
  const std::regex re(R"(^\s+(\w+)\s+(\d+) matches\s+rms [\d.]+ px\s+mean shift \(([-+\d.]+), ([-+\d.]+)\) px)");
  while (std::getline(s, line)) {
    std::smatch m;
    if (!std::regex_search(line, m, re)) break;
    lines[m[1]] = {std::stoi(m[2]), std::stod(m[3]), std::stod(m[4])};
  }
  return lines;
}

TEST(EdgeBiasTool, AThinBeamCapturesEdgesLieOnTheImageEdgesAtTheTruth) {
  const CliResult r = runTool({thinBeamCapture().string()});
  ASSERT_EQ(r.code, 0) << r.err;
  const auto off = typeLines(r.out, "off");
  ASSERT_EQ(off.size(), 3u) << r.out;  // office has all three kinds of edges
  for (const auto& [type, line] : off) {
    EXPECT_GE(line.matches, 100) << type;
    // Measured: plane intersections and intensity edges at most 0.06 px on either axis. A depth
    // jump's last point on the foreground lies up to one pulse spacing inside the silhouette (3 s
    // of Avia: -0.23 px along y).
    const double bound = type == "depth_discontinuous" ? 0.5 : 0.2;
    EXPECT_LT(std::abs(line.shift_x), bound) << type << "\n" << r.out;
    EXPECT_LT(std::abs(line.shift_y), bound) << type << "\n" << r.out;
  }
  // The pull of all matches together: one Gauss-Newton step from the truth (measured: at most
  // 0.024 deg and 0.08 cm on any axis).
  std::smatch m;
  const std::regex all(R"(\n\s+all\s+rotation ([-+\d.]+) ([-+\d.]+) ([-+\d.]+)\s+translation ([-+\d.]+) ([-+\d.]+) ([-+\d.]+))");
  ASSERT_TRUE(std::regex_search(r.out, m, all)) << r.out;
  for (int i = 1; i <= 3; ++i) EXPECT_LT(std::abs(std::stod(m[i])), 0.05) << "rotation (deg)\n" << r.out;
  for (int i = 4; i <= 6; ++i) EXPECT_LT(std::abs(std::stod(m[i])), 0.25) << "translation (cm)\n" << r.out;
}

TEST(EdgeBiasTool, WithThePullOffItPullsWithTheUncorrectedMatches) {
  // A thin beam's depth jumps are not inflated: its capture calibrates with the correction off,
  // and EDGE_BIAS_PULL=off gives the pull of those matches.
  const CliResult on = runTool({thinBeamCapture().string()});
  const CliResult off = runTool({thinBeamCapture().string()}, "EDGE_BIAS_PULL", "off");
  ASSERT_EQ(on.code, 0) << on.err;
  ASSERT_EQ(off.code, 0) << off.err;
  EXPECT_EQ(on.out.find("pull at the ground truth, beam correction off"), std::string::npos) << on.out;
  ASSERT_NE(off.out.find("pull at the ground truth, beam correction off"), std::string::npos) << off.out;
  const std::regex dd(R"(\n\s+depth_discontinuous\s+rotation ([-+\d.]+) ([-+\d.]+) ([-+\d.]+)\s+translation ([-+\d.]+) ([-+\d.]+) ([-+\d.]+))");
  std::smatch a, b;
  ASSERT_TRUE(std::regex_search(on.out, a, dd)) << on.out;
  ASSERT_TRUE(std::regex_search(off.out, b, dd)) << off.out;
  EXPECT_NE(a.str(0), b.str(0)) << "the correction moves the depth jumps' points, so their pull differs";
  // Measured on this capture: at most 0.027 deg and 0.17 cm on any axis, all matches together.
  const std::regex all(R"(\n\s+all\s+rotation ([-+\d.]+) ([-+\d.]+) ([-+\d.]+)\s+translation ([-+\d.]+) ([-+\d.]+) ([-+\d.]+))");
  std::smatch m;
  ASSERT_TRUE(std::regex_search(off.out, m, all)) << off.out;
  for (int i = 1; i <= 3; ++i) EXPECT_LT(std::abs(std::stod(m[i])), 0.05) << "rotation (deg)\n" << off.out;
  for (int i = 4; i <= 6; ++i) EXPECT_LT(std::abs(std::stod(m[i])), 0.25) << "translation (cm)\n" << off.out;
}

TEST(EdgeBiasTool, ItsCsvHoldsEveryMatchWithTheImageContrastAcrossIt) {
  const fs::path csv = scratchRoot() / "matches.csv";
  const CliResult r = runTool({thinBeamCapture().string()}, "EDGE_BIAS_CSV", csv.string());
  ASSERT_EQ(r.code, 0) << r.err;
  int printed = 0;
  for (const auto& [type, line] : typeLines(r.out, "off")) printed += line.matches;
  std::istringstream s(mfcalib::readText(csv));
  std::string header;
  std::getline(s, header);
  EXPECT_EQ(header, "type,u,v,nx,ny,d,range,outward_px,bias_px,fg_intensity,bg_intensity,bg_range,contrast,line_contrast");
  int rows = 0, with_contrast = 0;
  for (std::string line; std::getline(s, line);) {
    ++rows;
    std::vector<double> f;
    std::istringstream ls(line);
    for (std::string cell; std::getline(ls, cell, ',');) f.push_back(std::stod(cell));
    ASSERT_EQ(f.size(), 14u) << line;
    for (const int c : {12, 13}) {
      EXPECT_GE(f[c], 0.0) << line;
      EXPECT_LE(f[c], 255.0) << line;
    }
    // A LiDAR edge at the truth lies on an image edge: its projection shows a contrast (measured:
    // 97 % of the matches at 5 grey levels or more).
    if (f[12] >= 5.0) ++with_contrast;
  }
  EXPECT_EQ(rows, printed) << "one row per match of the uncorrected section";
  EXPECT_GT(with_contrast, rows * 9 / 10) << with_contrast << " of " << rows;
}

TEST(EdgeBiasTool, AContrastFloorAboveEveryContrastLeavesNoMatchAndSaysThereIsNoPull) {
  const CliResult r = runTool({thinBeamCapture().string()}, "EDGE_BIAS_MIN_CONTRAST", "256");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(typeLines(r.out, "off").empty()) << r.out;
  EXPECT_TRUE(typeLines(r.out, "ON").empty()) << r.out;
  EXPECT_NE(r.out.find("no matches, no pull"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("translation"), std::string::npos) << "a pull of nothing must not be printed as zero\n" << r.out;
}

TEST(EdgeBiasTool, ACaptureWithoutGroundTruthIsRefusedInOneLine) {
  const fs::path dir = scratchRoot() / "no-truth";
  fs::remove_all(dir);
  fs::copy(thinBeamCapture(), dir, fs::copy_options::recursive);
  fs::remove(dir / "ground_truth.yaml");
  std::string manifest = mfcalib::readText(dir / "capture.yaml");
  manifest = std::regex_replace(manifest, std::regex("ground_truth:[^\n]*\n"), "");
  mfcalib::writeTextAtomic(dir / "capture.yaml", manifest);
  const CliResult r = runTool({dir.string()});
  EXPECT_EQ(r.code, 1);
  ASSERT_EQ(r.errLines().size(), 1u) << r.err;
  EXPECT_NE(r.err.find("no ground truth"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find(dir.string()), std::string::npos) << r.err;
  EXPECT_TRUE(r.out.empty()) << r.out;
}

TEST(EdgeBiasTool, WithoutACaptureItPrintsItsUsage) {
  const CliResult r = runTool({});
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("usage: bench_edge_bias CAPTURE_DIR"), std::string::npos) << r.err;
}

}  // namespace
