#pragma once
// One exception type for every recoverable failure in the libraries. The CLI catches it, prints
// what() on one line and exits non-zero; nothing in the libraries calls exit() or aborts.
#include <filesystem>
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

}  // namespace mfcalib
