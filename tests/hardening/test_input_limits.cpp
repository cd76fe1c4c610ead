// The hostile-input corpus (tests/hardening/hostile, written by scripts/make-hostile-corpus.py):
// every tool, given any input of under 1 MB, refuses it or succeeds within 5 s of CPU time and
// 512 MB of peak resident memory, with one line naming the file and the problem; no signal, no
// hang, no output for a refused input, no exit 0 with an empty result. FIFOs, devices, symbolic
// link loops and the like cannot live in git: each case names them and the test makes them in its
// copy of the case.
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <map>

#include "cli_run.hpp"

namespace fs = std::filesystem;
using namespace mfcalib;

namespace {

const fs::path kHostile = fs::path(MFCALIB_SOURCE_DIR) / "tests/hardening/hostile";
constexpr double kMaxCpuSeconds = 5.0;
constexpr double kMaxPeakMb = 512.0;
constexpr std::uintmax_t kMaxInputBytes = 1u << 20;

struct Case {
  std::string run, file, problem;
  int exit = -1;
  std::vector<std::string> specials;
};

Case readCase(const fs::path& file) {
  Case c;
  std::map<std::string, std::string> kv;
  std::ifstream in(file);
  for (std::string line; std::getline(in, line);) {
    const auto colon = line.find(": ");
    if (colon == std::string::npos) continue;
    const std::string key = line.substr(0, colon), value = line.substr(colon + 2);
    if (key == "special") c.specials.push_back(value);
    else kv[key] = value;
  }
  c.run = kv.at("run");
  c.exit = std::stoi(kv.at("exit"));
  c.file = kv.at("file");
  c.problem = kv.at("problem");
  return c;
}

std::vector<std::string> caseNames() {
  std::vector<std::string> names;
  if (!fs::is_directory(kHostile)) return names;
  for (const auto& e : fs::directory_iterator(kHostile))
    if (e.is_directory() && fs::exists(e.path() / "case.txt")) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

std::string replaceAll(std::string s, const std::string& what, const std::string& with) {
  for (std::size_t at = s.find(what); at != std::string::npos; at = s.find(what, at + with.size())) s.replace(at, what.size(), with);
  return s;
}

bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

// What git cannot hold, made in the copy of the case.
void makeSpecial(const std::string& spec, const fs::path& dir, const fs::path& out) {
  std::istringstream in(spec);
  std::string kind, name, target;
  in >> kind >> name >> target;
  const fs::path p = dir / name;
  fs::remove_all(p);
  if (kind == "fifo") {
    ASSERT_EQ(::mkfifo(p.c_str(), 0644), 0) << p;
  } else if (kind == "devzero") {
    fs::create_symlink("/dev/zero", p);
  } else if (kind == "loop") {
    fs::create_symlink(name, p);  // a link to itself
  } else if (kind == "dangling") {
    fs::create_symlink(name + ".missing", p);
  } else if (kind == "folder") {
    fs::create_directory(p);
  } else if (kind == "link") {
    fs::create_symlink(target, p);
  } else if (kind == "outfolder") {
    fs::create_directories(out);
    writeTextAtomic(out / "notes.txt", "a user's own file: must survive\n");
  } else {
    FAIL() << "unknown special '" << spec << "'";
  }
}

class HostileInput : public ::testing::TestWithParam<std::string> {};

}  // namespace

TEST(HostileCorpus, HasTheGeneratedCasesAndEachIsUnder1MB) {
  const auto names = caseNames();
  EXPECT_GE(names.size(), 97u) << "run python3 scripts/make-hostile-corpus.py";
  for (const auto& n : names)
    for (const auto& f : test::filesUnder(kHostile / n)) EXPECT_LT(fs::file_size(f), kMaxInputBytes) << f;
}

TEST_P(HostileInput, RefusedOrDoneWithinLimitsWithOneLineNamingTheFile) {
  const Case c = readCase(kHostile / GetParam() / "case.txt");
  const fs::path work = test::freshTempDir("hostile_" + GetParam());
  fs::copy(kHostile / "base", work / "base", fs::copy_options::recursive);
  const fs::path dir = work / GetParam(), out = work / "out";
  fs::copy(kHostile / GetParam(), dir, fs::copy_options::recursive);
  for (const auto& s : c.specials) makeSpecial(s, dir, out);
  auto before = test::filesUnder(out);
  std::sort(before.begin(), before.end());

  std::string line = replaceAll(replaceAll(c.run, "{case}", dir.string()), "{out}", out.string());
  test::RunLimits limits;
  limits.timeout_s = 30;  // wall: a hang on a FIFO uses no CPU; the 5 s bound is on CPU time
  limits.cpu_limit_s = 20;
  const test::CliResult r = test::runMfcalib(test::splitArgs(line), work / "run", limits);
  const std::string all = "mfcalib " + line + "\nexit " + std::to_string(r.code) + "\nstderr:\n" + r.err + "stdout:\n" + r.out;
  const auto err_lines = r.errLines();
  std::printf("LIMITS %-34s exit %d  cpu %.2f s  wall %.2f s  peak %3.0f MB  %s\n", GetParam().c_str(), r.code,
              r.cpu_seconds, r.seconds, r.peak_mb, err_lines.empty() ? "" : err_lines.back().c_str());

  EXPECT_NE(r.code, 124) << "hung past the time bound\n" << all;
  EXPECT_LT(r.code, 128) << "killed by signal " << r.code - 128 << "\n" << all;
  EXPECT_LT(r.cpu_seconds, kMaxCpuSeconds) << all;
  EXPECT_LT(r.peak_mb, kMaxPeakMb) << all;
  EXPECT_EQ(r.code, c.exit) << all;

  std::vector<std::string> lines = r.errLines();
  lines.erase(std::remove_if(lines.begin(), lines.end(),
                             [](const std::string& l) { return l.rfind("mfcalib: warning: ", 0) == 0; }),
              lines.end());
  if (c.exit != 0) {
    ASSERT_EQ(lines.size(), 1u) << "not one line\n" << all;
    const std::string& msg = lines[0];
    EXPECT_EQ(msg.rfind(c.exit == 2 ? "mfcalib: usage error: " : "mfcalib: error: ", 0), 0u) << all;
    if (c.file != "-") {
      EXPECT_TRUE(contains(msg, c.file)) << "the message does not name " << c.file << "\n" << all;
    }
    EXPECT_TRUE(contains(msg, c.problem)) << "the message does not say '" << c.problem << "'\n" << all;
    // Nothing written: no output (a folder that was there keeps exactly its files), no temporary.
    auto after = test::filesUnder(out);
    std::sort(after.begin(), after.end());
    EXPECT_EQ(after, before) << all;
    EXPECT_FALSE(fs::exists(fs::path(out.string() + ".glb")));
  } else {
    EXPECT_TRUE(lines.empty()) << all;
    // A success is a whole, non-empty capture that the reader accepts.
    ASSERT_TRUE(fs::exists(out / "capture.yaml")) << all;
    const test::CliResult info = test::runMfcalib(test::splitArgs("info " + out.string()), work / "info", limits);
    EXPECT_EQ(info.code, 0) << info.err;
    EXPECT_TRUE(contains(info.out, "points")) << info.out;
  }
  for (const auto& e : fs::directory_iterator(work))
    EXPECT_FALSE(contains(e.path().filename().string(), ".partial-")) << "a temporary folder was left: " << e.path();
  fs::remove_all(work);
}

INSTANTIATE_TEST_SUITE_P(Hostile, HostileInput, ::testing::ValuesIn(caseNames()),
                         [](const ::testing::TestParamInfo<std::string>& info) { return info.param; });
