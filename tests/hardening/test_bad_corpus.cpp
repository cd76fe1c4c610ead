// The bad-input corpus (tests/hardening/corpus, written by scripts/make-bad-corpus.py): for every
// case `mfcalib calibrate` must exit with the expected code within a time bound, say in one line
// which file is wrong and what is wrong with it, not crash, and leave no partial output file.
// `mfcalib info` on the same folder must not crash or hang either.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <map>

#include "cli_run.hpp"

namespace fs = std::filesystem;
using namespace mfcalib;

namespace {

const fs::path kCorpus = fs::path(MFCALIB_SOURCE_DIR) / "tests/hardening/corpus";

std::vector<std::string> caseNames() {
  std::vector<std::string> names;
  if (!fs::is_directory(kCorpus)) return names;
  for (const auto& e : fs::directory_iterator(kCorpus))
    if (e.is_directory() && fs::exists(e.path() / "expect.txt")) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

struct Expect {
  int exit = -1;
  std::string file, problem, warning;  // warning: empty, or words a warning line must hold
};

Expect readExpect(const fs::path& file) {
  std::map<std::string, std::string> kv;
  std::ifstream in(file);
  for (std::string line; std::getline(in, line);) {
    const auto colon = line.find(": ");
    if (colon != std::string::npos) kv[line.substr(0, colon)] = line.substr(colon + 2);
  }
  return {std::stoi(kv.at("exit")), kv.at("file"), kv.at("problem"), kv.count("warning") ? kv.at("warning") : ""};
}

bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

class BadCorpus : public ::testing::TestWithParam<std::string> {};

}  // namespace

TEST(BadCorpusSize, HasTheGeneratedCases) {
  // make-bad-corpus.py writes 58 cases; fewer means the corpus was not regenerated or got lost.
  EXPECT_GE(caseNames().size(), 58u) << "run python3 scripts/make-bad-corpus.py";
}

TEST_P(BadCorpus, CalibrateRefusesWithOneLineNamingTheFile) {
  const fs::path dir = kCorpus / GetParam();
  const Expect want = readExpect(dir / "expect.txt");
  const fs::path work = test::freshTempDir("corpus_" + GetParam());
  const fs::path out = work / "out";
  const test::CliResult r =
      test::runMfcalib("calibrate -q '" + dir.string() + "' -o '" + out.string() + "' --no-pictures", work / "calibrate");
  const std::string all = "exit " + std::to_string(r.code) + "\nstderr:\n" + r.err + "stdout:\n" + r.out;

  std::printf("LIMITS %-34s exit %d  cpu %.2f s  wall %.2f s  peak %3.0f MB\n", GetParam().c_str(), r.code, r.cpu_seconds,
              r.seconds, r.peak_mb);
  EXPECT_NE(r.code, 124) << "hung past the time bound\n" << all;
  EXPECT_LT(r.code, 128) << "crashed (signal " << r.code - 128 << ")\n" << all;
  EXPECT_LT(r.seconds, 30.0) << all;
  // The bound of docs/reliability.md for any input under 1 MB (test_input_limits.cpp holds the rest).
  EXPECT_LT(r.cpu_seconds, 5.0) << all;
  EXPECT_LT(r.peak_mb, 512.0) << all;
  EXPECT_EQ(r.code, want.exit) << all;

  // One line about the problem (warnings before it are allowed, a sanitizer report or a stack is
  // not); a run that did not converge adds the line saying which result file it wrote.
  std::vector<std::string> lines = r.errLines(), warnings;
  for (const auto& l : lines)
    if (l.rfind("mfcalib: warning: ", 0) == 0) warnings.push_back(l);
  lines.erase(std::remove_if(lines.begin(), lines.end(), [](const std::string& l) { return l.rfind("mfcalib: warning: ", 0) == 0; }),
              lines.end());
  if (want.exit == 3 && lines.size() == 2 && lines[1].rfind("wrote ", 0) == 0) lines.pop_back();
  ASSERT_EQ(lines.size(), 1u) << all;
  if (!want.warning.empty()) {
    bool found = false;
    for (const auto& w : warnings) found = found || contains(w, want.warning);
    EXPECT_TRUE(found) << "no warning says '" << want.warning << "'\n" << all;
  }
  const std::string& msg = lines[0];
  if (want.exit == 1) {
    EXPECT_EQ(msg.rfind("mfcalib: error: ", 0), 0u) << all;
  }
  if (want.exit == 3) {
    EXPECT_TRUE(contains(msg, "NOT CONVERGED")) << all;
  }
  if (want.file != "-") {
    EXPECT_TRUE(contains(msg, want.file)) << "the message does not name " << want.file << "\n" << all;
  }
  EXPECT_TRUE(contains(msg, want.problem)) << "the message does not say '" << want.problem << "'\n" << all;

  // No partial output: a refused input writes nothing; a run that did not converge writes a
  // complete result.json and no extrinsic. Never a temporary left behind.
  const auto files = test::filesUnder(out);
  for (const auto& f : files) EXPECT_FALSE(contains(f.filename().string(), ".tmp-")) << f;
  if (want.exit == 1) {
    EXPECT_TRUE(files.empty()) << "output written for a refused input: " << files.front();
  }
  if (want.exit == 3) {
    EXPECT_FALSE(fs::exists(out / "extrinsic.yaml"));
    ASSERT_TRUE(fs::exists(out / "result.json"));
    EXPECT_TRUE(contains(readText(out / "result.json"), "\"converged\": false"));
  }
  fs::remove_all(work);
}

TEST_P(BadCorpus, InfoDoesNotCrashOrHang) {
  const fs::path dir = kCorpus / GetParam();
  const fs::path work = test::freshTempDir("info_" + GetParam());
  const test::CliResult r = test::runMfcalib("info '" + dir.string() + "'", work / "info");
  EXPECT_TRUE(r.code == 0 || r.code == 1) << "exit " << r.code << "\n" << r.err;
  EXPECT_LT(r.seconds, 30.0);
  EXPECT_LT(r.cpu_seconds, 5.0);
  EXPECT_LT(r.peak_mb, 512.0);
  if (r.code == 1) {
    const auto lines = r.errLines();
    ASSERT_FALSE(lines.empty());
    EXPECT_EQ(lines.back().rfind("mfcalib: error: ", 0), 0u) << r.err;
  }
  fs::remove_all(work);
}

INSTANTIATE_TEST_SUITE_P(Corpus, BadCorpus, ::testing::ValuesIn(caseNames()),
                         [](const ::testing::TestParamInfo<std::string>& info) { return info.param; });
