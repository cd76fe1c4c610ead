// calib/ follows its data path: common < lidar_edges | image_edges < registration < search <
// calibrator < pipeline < io. No file of a lower stage includes a higher one, the two edge
// extractors do not include each other, and tests use public headers only. This reads the source
// tree; a failure names the file, the include and the rule.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <string>

namespace fs = std::filesystem;

namespace {

const fs::path kCalib = fs::path(MFCALIB_SOURCE_DIR) / "calib";

// The stage of a path relative to calib/include/mfcalib/calib/ or calib/src/ (-1: not a stage file).
int layerOf(const std::string& rel) {
  static const std::map<std::string, int> folders = {{"common", 0},       {"lidar_edges", 1}, {"image_edges", 1},
                                                     {"registration", 2}, {"search", 3},      {"io", 6}};
  static const std::map<std::string, int> files = {{"calibration_result.hpp", 3}, {"calibrator.hpp", 4},
                                                   {"calibrator.cpp", 4},         {"pipeline.hpp", 5},
                                                   {"pipeline.cpp", 5}};
  const std::size_t slash = rel.find('/');
  if (slash == std::string::npos) {
    const auto it = files.find(rel);
    return it == files.end() ? -1 : it->second;
  }
  const auto it = folders.find(rel.substr(0, slash));
  return it == folders.end() ? -1 : it->second;
}

std::string folderOf(const std::string& rel) {
  const std::size_t slash = rel.find('/');
  return slash == std::string::npos ? "" : rel.substr(0, slash);
}

std::vector<std::pair<int, std::string>> includes(const fs::path& file) {
  static const std::regex inc(R"re(^\s*#\s*include\s+"([^"]+)")re");
  std::vector<std::pair<int, std::string>> out;
  std::ifstream in(file);
  std::string line;
  for (int n = 1; std::getline(in, line); ++n) {
    std::smatch m;
    if (std::regex_search(line, m, inc)) out.emplace_back(n, m[1]);
  }
  return out;
}

// The stage-relative path an include names ("" when it is not a calib stage file).
std::string target(const std::string& inc) {
  const std::string pub = "mfcalib/calib/";
  if (inc.rfind(pub, 0) == 0) return inc.substr(pub.size());
  if (layerOf(inc) >= 0 && inc.find('/') != std::string::npos) return inc;  // a private "stage/x.hpp"
  return "";
}

}  // namespace

TEST(Layout, NoStageIncludesAHigherOne) {
  int files = 0;
  for (const fs::path& root : {kCalib / "include/mfcalib/calib", kCalib / "src"}) {
    ASSERT_TRUE(fs::is_directory(root)) << root;
    for (const auto& e : fs::recursive_directory_iterator(root)) {
      if (!e.is_regular_file()) continue;
      const std::string rel = fs::relative(e.path(), root).generic_string();
      const int own = layerOf(rel);
      ASSERT_GE(own, 0) << e.path() << " is in no stage folder (common, lidar_edges, image_edges, registration, search, io)";
      ++files;
      for (const auto& [line, inc] : includes(e.path())) {
        const std::string t = target(inc);
        if (t.empty()) continue;
        const int other = layerOf(t);
        EXPECT_LE(other, own) << e.path() << ":" << line << " includes " << inc << ", a later stage";
        const std::string a = folderOf(rel), b = folderOf(t);
        EXPECT_FALSE(own == 1 && other == 1 && a != b)
            << e.path() << ":" << line << " includes " << inc << ": the LiDAR and image edge extractors are independent";
      }
    }
  }
  EXPECT_GT(files, 60);
}

TEST(Layout, TestsUsePublicHeadersOnly) {
  for (const auto& e : fs::recursive_directory_iterator(fs::path(MFCALIB_SOURCE_DIR) / "tests")) {
    if (!e.is_regular_file() || (e.path().extension() != ".cpp" && e.path().extension() != ".hpp")) continue;
    for (const auto& [line, inc] : includes(e.path()))
      EXPECT_EQ(inc.find("calib/src/"), std::string::npos) << e.path() << ":" << line << " includes a private header " << inc;
  }
}
