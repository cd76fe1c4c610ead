// docs/ describes what is: no page names a commit hash or an issue number (history belongs in
// CHANGELOG.md), says "Update, <date>", or has a table cell too long to read (over 400 characters).
// The checks are plain functions, tested on lines built for them, then run over every page.
#include <gtest/gtest.h>

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

namespace {

constexpr std::size_t kMaxCellChars = 400;

bool isHexLower(char c) { return (c >= '0' && c <= '9') || (c >= 'a' && c <= 'f'); }
bool isWordChar(char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_'; }

// Characters that join a hex run to a longer name: a capture folder `lab-avia-30s-ea2db5e4`, a
// file `a1b2c3d.json` or a path keep their hex parts; only a hex word standing alone is a hash.
bool joinsBefore(const std::string& s, std::size_t i) {
  if (i == 0) return false;
  const char c = s[i - 1];
  if (isWordChar(c) || c == '-' || c == '/') return true;
  return c == '.' && i >= 2 && isWordChar(s[i - 2]);
}
bool joinsAfter(const std::string& s, std::size_t end) {
  if (end >= s.size()) return false;
  const char c = s[end];
  if (isWordChar(c) || c == '-' || c == '/') return true;
  return c == '.' && end + 1 < s.size() && isWordChar(s[end + 1]);
}

// Hex words of 7-40 lower-case digits with at least one letter and one digit: git's hashes.
std::vector<std::string> commitHashes(const std::string& line) {
  std::vector<std::string> found;
  std::size_t i = 0;
  while (i < line.size()) {
    if (!isHexLower(line[i])) {
      ++i;
      continue;
    }
    std::size_t end = i;
    while (end < line.size() && isHexLower(line[end])) ++end;
    const std::string run = line.substr(i, end - i);
    const bool has_letter = std::any_of(run.begin(), run.end(), [](char c) { return c >= 'a'; });
    const bool has_digit = std::any_of(run.begin(), run.end(), [](char c) { return c <= '9'; });
    if (run.size() >= 7 && run.size() <= 40 && has_letter && has_digit && !joinsBefore(line, i) &&
        !joinsAfter(line, end))
      found.push_back(run);
    i = end;
  }
  return found;
}

// "issue 7", "issue #12", "issues #5", and a bare "#12" (but not the verb: "issues 16-wide packets").
std::vector<std::string> issueNumbers(const std::string& line) {
  static const std::regex pattern(R"((\b[Ii]ssue\s+#?\d+|\b[Ii]ssues\s+#\d+)|((^|[^&\w])#\d+\b))");
  std::vector<std::string> found;
  for (auto it = std::sregex_iterator(line.begin(), line.end(), pattern); it != std::sregex_iterator(); ++it)
    found.push_back((*it)[1].matched ? (*it)[1].str() : (*it)[2].str());
  return found;
}

std::vector<std::string> datedUpdates(const std::string& line) {
  static const std::regex pattern(R"(\bUpdate,\s*\d{4}-\d{2}-\d{2})");
  std::vector<std::string> found;
  for (auto it = std::sregex_iterator(line.begin(), line.end(), pattern); it != std::sregex_iterator(); ++it)
    found.push_back(it->str());
  return found;
}

std::size_t utf8Length(const std::string& s) {
  return static_cast<std::size_t>(
      std::count_if(s.begin(), s.end(), [](char c) { return (static_cast<unsigned char>(c) & 0xC0) != 0x80; }));
}

// Cells of a Markdown table row (split at unescaped '|', as GitHub does) longer than the limit.
std::vector<std::string> longCells(const std::string& line) {
  std::vector<std::string> found;
  const auto first = line.find_first_not_of(" \t");
  if (first == std::string::npos || line[first] != '|') return found;
  std::string cell;
  auto flush = [&] {
    const auto b = cell.find_first_not_of(" \t");
    const auto e = cell.find_last_not_of(" \t\r");
    const std::string trimmed = b == std::string::npos ? "" : cell.substr(b, e - b + 1);
    if (utf8Length(trimmed) > kMaxCellChars)
      found.push_back(std::to_string(utf8Length(trimmed)) + " characters: " + trimmed.substr(0, 80) + " ...");
    cell.clear();
  };
  for (std::size_t i = first + 1; i < line.size(); ++i) {
    if (line[i] == '|' && line[i - 1] != '\\')
      flush();
    else
      cell += line[i];
  }
  flush();
  return found;
}

struct Finding {
  int line;
  std::string what;
};

// Every finding of one page; table cells are not looked for inside fenced code blocks.
std::vector<Finding> checkPage(std::istream& in) {
  std::vector<Finding> findings;
  std::string line;
  bool in_fence = false;
  for (int number = 1; std::getline(in, line); ++number) {
    const auto first = line.find_first_not_of(" \t");
    if (first != std::string::npos && line.compare(first, 3, "```") == 0) in_fence = !in_fence;
    for (const auto& h : commitHashes(line)) findings.push_back({number, "commit hash '" + h + "'"});
    for (const auto& n : issueNumbers(line)) findings.push_back({number, "issue number '" + n + "'"});
    for (const auto& u : datedUpdates(line)) findings.push_back({number, "dated update '" + u + "'"});
    if (!in_fence)
      for (const auto& c : longCells(line)) findings.push_back({number, "table cell of " + c});
  }
  return findings;
}

std::vector<Finding> checkText(const std::string& text) {
  std::istringstream in(text);
  return checkPage(in);
}

}  // namespace

TEST(DocsReference, FindsCommitHashes) {
  EXPECT_EQ(commitHashes("At 1267cc0 the beam was clipped."), std::vector<std::string>{"1267cc0"});
  EXPECT_EQ(commitHashes("measured at `90c56a3`, then at commit 3771a0fdeadbeef01."),
            (std::vector<std::string>{"90c56a3", "3771a0fdeadbeef01"}));
  EXPECT_EQ(commitHashes("(b24a75b)"), std::vector<std::string>{"b24a75b"});
}

TEST(DocsReference, LeavesNumbersWordsAndNamesAlone) {
  EXPECT_TRUE(commitHashes("out/validate/captures/lab-avia-30s-ea2db5e4 -o OUT").empty());
  EXPECT_TRUE(commitHashes("7,058,201 true surface points, 3310.9799132911535, 1234567").empty());
  EXPECT_TRUE(commitHashes("a decade faced, deadbeef, 0x1a2b3c4d").empty());
  EXPECT_TRUE(commitHashes("--pose 0.0121008,-0.999863,-0.0112902").empty());
  EXPECT_TRUE(commitHashes("a6507d").empty());  // six digits are too few for a hash here
}

TEST(DocsReference, FindsIssueNumbers) {
  EXPECT_EQ(issueNumbers("Status: issue 7 is blocked"), std::vector<std::string>{"issue 7"});
  EXPECT_EQ(issueNumbers("see #12."), std::vector<std::string>{" #12"});
  EXPECT_EQ(issueNumbers("Issue #5's target"), std::vector<std::string>{"Issue #5"});
  EXPECT_EQ(issueNumbers("issues #5 and #6").size(), 2u);
  EXPECT_TRUE(issueNumbers("# Title, #SBATCH --array, &#39;, the issue asks for 8 of 10").empty());
  EXPECT_TRUE(issueNumbers("Scene::intersect, which issues 16-wide packets").empty());
}

TEST(DocsReference, FindsDatedUpdates) {
  EXPECT_EQ(datedUpdates("*Update, 2026-12-17 (idle):*").size(), 1u);
  EXPECT_TRUE(datedUpdates("An update of the table").empty());
}

TEST(DocsReference, FindsLongTableCells) {
  const std::string long_cell(401, 'x');
  EXPECT_EQ(longCells("| a | " + long_cell + " |").size(), 1u);
  EXPECT_TRUE(longCells("| a | " + std::string(400, 'x') + " |").empty());
  EXPECT_TRUE(longCells(long_cell).empty());  // prose, not a table row
  // Characters, not bytes: 400 degree signs are 800 bytes.
  std::string degrees;
  for (int i = 0; i < 400; ++i) degrees += "\xC2\xB0";
  EXPECT_TRUE(longCells("| " + degrees + " |").empty());
  // An escaped pipe stays in its cell.
  EXPECT_EQ(longCells("| " + std::string(200, 'x') + "\\|" + std::string(200, 'x') + " |").size(), 1u);
}

TEST(DocsReference, NamesTheLineAndSkipsCodeBlocksForCells) {
  const std::string long_row = "| " + std::string(500, 'y') + " |";
  const auto findings = checkText("# Page\n\nfine\nAt 1267cc0.\n```\n" + long_row + "\n```\n" + long_row + "\n");
  ASSERT_EQ(findings.size(), 2u);
  EXPECT_EQ(findings[0].line, 4);
  EXPECT_NE(findings[0].what.find("1267cc0"), std::string::npos);
  EXPECT_EQ(findings[1].line, 8);
  EXPECT_NE(findings[1].what.find("500 characters"), std::string::npos);
}

// The pages themselves.
TEST(DocsReference, PagesDescribeWhatIs) {
  const std::filesystem::path docs = std::filesystem::path(MFCALIB_SOURCE_DIR) / "docs";
  ASSERT_TRUE(std::filesystem::is_directory(docs)) << docs;
  std::vector<std::filesystem::path> pages;
  for (const auto& entry : std::filesystem::directory_iterator(docs))
    if (entry.path().extension() == ".md") pages.push_back(entry.path());
  std::sort(pages.begin(), pages.end());
  ASSERT_FALSE(pages.empty()) << "no .md page in " << docs;
  for (const auto& page : pages) {
    std::ifstream in(page);
    ASSERT_TRUE(in) << page;
    for (const auto& f : checkPage(in))
      ADD_FAILURE() << "docs/" << page.filename().string() << ":" << f.line << ": " << f.what;
  }
}
