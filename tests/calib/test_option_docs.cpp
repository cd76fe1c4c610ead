// docs/calibrator.md's option tables are generated from the option registry; this fails when the
// page's copy is stale, and checks what every row must have (a unit column, a one-line meaning).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <vector>

#include "mfcalib/calib/io/option_docs.hpp"

using namespace mfcalib::calib;

namespace {

std::string readFile(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

}  // namespace

TEST(OptionDocs, CalibratorPageHoldsTheGeneratedTables) {
  const std::filesystem::path page = std::filesystem::path(MFCALIB_SOURCE_DIR) / "docs/calibrator.md";
  const std::string text = readFile(page);
  const std::size_t begin = text.find(kOptionDocsBegin);
  const std::size_t end = text.find(kOptionDocsEnd);
  ASSERT_NE(begin, std::string::npos) << page << " has no line " << kOptionDocsBegin;
  ASSERT_NE(end, std::string::npos) << page << " has no line " << kOptionDocsEnd;
  const std::size_t from = text.find('\n', begin) + 1;
  const std::string copy = text.substr(from, end - from);
  EXPECT_EQ(copy, optionTableMarkdown()) << page << "'s option tables are stale: run scripts/update-option-docs.sh";
}

TEST(OptionDocs, EveryRowHasAShortMeaning) {
  std::istringstream lines(optionTableMarkdown());
  std::string line;
  int rows = 0;
  while (std::getline(lines, line)) {
    if (line.rfind("| `", 0) != 0) continue;
    ++rows;
    // | `key` | `default` | unit | meaning |
    std::vector<std::string> cells;
    std::size_t start = 2;
    for (std::size_t bar; (bar = line.find(" | ", start)) != std::string::npos; start = bar + 3)
      cells.push_back(line.substr(start, bar - start));
    ASSERT_EQ(cells.size(), 3u) << line;
    const std::string meaning = line.substr(start, line.size() - 2 - start);
    EXPECT_GT(meaning.size(), 10u) << "no meaning: " << line;
    EXPECT_LT(meaning.size(), 260u) << "not one line: " << line;
  }
  EXPECT_GT(rows, 150);
}
