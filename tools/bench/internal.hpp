#pragma once
// Private to the benchmark (benchmark.hpp): one scene, one calibration.
#include <filesystem>
#include <functional>
#include <string>

#include "bench/benchmark.hpp"
#include "bench/memory.hpp"

namespace mfcalib::bench::detail {

using Log = std::function<void(const std::string&)>;
inline void say(const Log& log, const std::string& line) {
  if (log) log(line);
}

SceneBench benchScene(const std::filesystem::path& file, const BenchOptions& options,
                      const std::filesystem::path& capture_dir, PeakMemory& memory, const Log& log);

/// `mfcalib calibrate` on a capture folder, results and pictures written into `out_dir`.
CalibrateBench benchCalibrate(const std::filesystem::path& capture, const BenchOptions& options,
                              const std::filesystem::path& out_dir, PeakMemory& memory, const Log& log);

}  // namespace mfcalib::bench::detail
