#pragma once
// Wall time of a stage, for CalibrationResult::timings and the progress lines.
#include <chrono>

namespace mfcalib::calib {

inline double secondsSince(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
}

}  // namespace mfcalib::calib
