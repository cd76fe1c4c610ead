#pragma once
// Runs the mfcalib executable as a user would, with a bound on its time and its address space, and
// keeps what it printed and what it cost (CPU time, peak resident memory from wait4). A crash or a
// sanitizer report is then visible as a signal exit code or a multi-line stderr.
#include <fcntl.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "mfcalib/core/atomic_file.hpp"

namespace mfcalib::test {

struct CliResult {
  int code = -1;          ///< exit code; 124 = killed by the time bound, 128 + n = signal n
  std::string out, err;   ///< stdout, stderr
  double seconds = 0.0;      ///< wall time
  double cpu_seconds = 0.0;  ///< user + system time of the process
  double peak_mb = 0.0;      ///< peak resident set size (ru_maxrss), MB
  std::vector<std::string> errLines() const {
    std::vector<std::string> lines;
    std::istringstream s(err);
    for (std::string l; std::getline(s, l);)
      if (!l.empty()) lines.push_back(l);
    return lines;
  }
};

struct RunLimits {
  int timeout_s = 60;  ///< wall time before SIGKILL (a hang on a FIFO uses no CPU)
  /// Address space (setrlimit RLIMIT_AS): a runaway allocation fails at once instead of swapping.
  /// Not the 512 MB bound itself: the libraries reserve address space they never touch (thread
  /// stacks, allocator arenas), so that bound is asserted on the peak resident memory.
  std::size_t address_space_bytes = std::size_t{4} << 30;
  int cpu_limit_s = 120;  ///< RLIMIT_CPU (SIGXCPU beyond it)
  /// RLIMIT_FSIZE, 0 = none: no file may grow beyond it, and a write past it fails with EFBIG
  /// (SIGXFSZ ignored), as on a full disk.
  std::size_t file_size_bytes = 0;
};

/// The mfcalib executable under test: the one built beside the tests, or $MFCALIB_TEST_BINARY (to
/// check that a test fails against an older build).
inline std::string mfcalibBinary() {
  const char* env = std::getenv("MFCALIB_TEST_BINARY");
  return env != nullptr && *env != '\0' ? std::string(env) : std::string(MFCALIB_BINARY);
}

/// Splits a command line at blanks; single quotes group (for paths holding blanks).
inline std::vector<std::string> splitArgs(const std::string& line) {
  std::vector<std::string> args;
  std::string cur;
  bool quoted = false, any = false;
  for (char c : line) {
    if (c == '\'') {
      quoted = !quoted;
      any = true;
    } else if (c == ' ' && !quoted) {
      if (any) args.push_back(cur);
      cur.clear();
      any = false;
    } else {
      cur += c;
      any = true;
    }
  }
  if (any) args.push_back(cur);
  return args;
}

/// `PROGRAM ARGS` under the limits, stdout and stderr into files next to `log_stem`.
inline CliResult runProgram(const std::string& program, const std::vector<std::string>& args,
                            const std::filesystem::path& log_stem, const RunLimits& limits = {}) {
  CliResult r;
  const std::string out = log_stem.string() + ".out", err = log_stem.string() + ".err";
  std::vector<std::string> argv_s = {program};
  argv_s.insert(argv_s.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& a : argv_s) argv.push_back(a.data());
  argv.push_back(nullptr);
  const auto t0 = std::chrono::steady_clock::now();
  const pid_t pid = ::fork();
  if (pid == 0) {
    const rlimit as{limits.address_space_bytes, limits.address_space_bytes};
    const rlimit cpu{static_cast<rlim_t>(limits.cpu_limit_s), static_cast<rlim_t>(limits.cpu_limit_s) + 5};
    ::setrlimit(RLIMIT_AS, &as);
    ::setrlimit(RLIMIT_CPU, &cpu);
    if (limits.file_size_bytes > 0) {
      const rlimit fsize{limits.file_size_bytes, limits.file_size_bytes};
      ::signal(SIGXFSZ, SIG_IGN);  // inherited through exec: writes then fail instead of killing
      ::setrlimit(RLIMIT_FSIZE, &fsize);
    }
    const int fo = ::open(out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    const int fe = ::open(err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    const int fi = ::open("/dev/null", O_RDONLY);
    ::dup2(fo, 1);
    ::dup2(fe, 2);
    ::dup2(fi, 0);
    ::execv(argv[0], argv.data());
    ::_exit(127);
  }
  int status = 0;
  rusage usage{};
  bool killed = false;
  for (;;) {
    const pid_t done = ::wait4(pid, &status, WNOHANG, &usage);
    if (done == pid) break;
    if (std::chrono::steady_clock::now() - t0 > std::chrono::seconds(limits.timeout_s) && !killed) {
      ::kill(pid, SIGKILL);
      killed = true;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  r.cpu_seconds = static_cast<double>(usage.ru_utime.tv_sec + usage.ru_stime.tv_sec) +
                  1e-6 * static_cast<double>(usage.ru_utime.tv_usec + usage.ru_stime.tv_usec);
  r.peak_mb = static_cast<double>(usage.ru_maxrss) / 1024.0;
  r.code = killed ? 124 : WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  r.out = readText(out);
  r.err = readText(err);
  return r;
}

/// `mfcalib ARGS` under the limits.
inline CliResult runMfcalib(const std::vector<std::string>& args, const std::filesystem::path& log_stem,
                            const RunLimits& limits = {}) {
  return runProgram(mfcalibBinary(), args, log_stem, limits);
}

/// The same with the arguments as one line (splitArgs).
inline CliResult runMfcalib(const std::string& args, const std::filesystem::path& log_stem, int timeout_s = 60) {
  RunLimits limits;
  limits.timeout_s = timeout_s;
  return runMfcalib(splitArgs(args), log_stem, limits);
}

/// A long run (a population's simulations and calibrations: 600 s wall, 1200 CPU-s at most), its
/// log under `dir`, which it creates.
inline CliResult runLongMfcalib(const std::string& args, const std::filesystem::path& dir) {
  std::filesystem::create_directories(dir);
  RunLimits limits;
  limits.timeout_s = 600;
  limits.cpu_limit_s = 1200;
  return runMfcalib(splitArgs(args), dir / "run", limits);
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
