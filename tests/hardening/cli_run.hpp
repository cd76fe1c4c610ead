#pragma once
// Runs the mfcalib executable as a user would, with a time bound, and keeps what it printed. A
// crash or a sanitizer report is then visible as a signal exit code or a multi-line stderr.
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include "mfcalib/core/atomic_file.hpp"

namespace mfcalib::test {

struct CliResult {
  int code = -1;          ///< exit code; 124 = killed by the time bound, 128 + n = signal n
  std::string out, err;   ///< stdout, stderr
  double seconds = 0.0;
  std::vector<std::string> errLines() const {
    std::vector<std::string> lines;
    std::istringstream s(err);
    for (std::string l; std::getline(s, l);)
      if (!l.empty()) lines.push_back(l);
    return lines;
  }
};

/// `mfcalib ARGS` under `timeout`, stdout and stderr into files next to `log_stem`.
inline CliResult runMfcalib(const std::string& args, const std::filesystem::path& log_stem, int timeout_s = 60) {
  CliResult r;
  const std::string out = log_stem.string() + ".out", err = log_stem.string() + ".err";
  const std::string cmd = "timeout -k 5 " + std::to_string(timeout_s) + " " + MFCALIB_BINARY + " " + args + " > '" +
                          out + "' 2> '" + err + "'";
  const auto t0 = std::chrono::steady_clock::now();
  const int status = std::system(cmd.c_str());
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  r.out = readText(out);
  r.err = readText(err);
  return r;
}

/// Every regular file under `dir` (recursively); empty when `dir` does not exist.
inline std::vector<std::filesystem::path> filesUnder(const std::filesystem::path& dir) {
  std::vector<std::filesystem::path> files;
  std::error_code ec;
  if (!std::filesystem::exists(dir, ec)) return files;
  // error_code overloads: a writer may rename or remove files while we look.
  for (std::filesystem::recursive_directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec))
    if (it->is_regular_file(ec)) files.push_back(it->path());
  return files;
}

/// A fresh folder under the system temp dir, unique to this process.
inline std::filesystem::path freshTempDir(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() /
                   ("mfcalib_hardening_" + std::to_string(::getpid())) / name;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

}  // namespace mfcalib::test
