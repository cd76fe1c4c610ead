#pragma once
// One exception type for every recoverable failure in the libraries. The CLI catches it, prints
// what() on one line and exits non-zero; nothing in the libraries calls exit() or aborts.
#include <filesystem>
#include <new>
#include <stdexcept>
#include <string>

namespace mfcalib {

/// Exit codes used by the CLI, so that scripts can tell failures apart.
enum class ExitCode : int {
  kOk = 0,
  kFailure = 1,        ///< generic failure (bad input, I/O)
  kUsage = 2,          ///< wrong command line
  kNotConverged = 3,   ///< the calibrator ran but does not trust its result
};

class Error : public std::runtime_error {
 public:
  explicit Error(const std::string& message, ExitCode code = ExitCode::kFailure)
      : std::runtime_error(message), code_(code) {}
  /// "FILE: message" — every reader names the file it rejects.
  Error(const std::filesystem::path& file, const std::string& message,
        ExitCode code = ExitCode::kFailure)
      : std::runtime_error(file.string() + ": " + message), code_(code) {}
  ExitCode code() const { return code_; }

 private:
  ExitCode code_;
};

/// Runs read() for `file`; whatever else escapes it becomes one mfcalib::Error naming the file:
/// std::bad_alloc ("not enough memory"), and any library exception (yaml-cpp, nlohmann::json,
/// std::filesystem, OpenImageIO's) with its message on one line. An mfcalib::Error passes unchanged.
template <typename F>
auto withFileErrors(const std::filesystem::path& file, F&& read) -> decltype(read()) {
  try {
    return read();
  } catch (const Error&) {
    throw;
  } catch (const std::bad_alloc&) {
    throw Error(file, "not enough memory to read it (the file declares more data than this machine can hold)");
  } catch (const std::exception& e) {
    std::string what = e.what();
    for (char& c : what)
      if (c == '\n' || c == '\r') c = ' ';
    throw Error(file, what);
  }
}

}  // namespace mfcalib
