#pragma once
// Wall time of one stage of a run (CalibrationResult::timings, result.json "timings").
#include <string>

namespace mfcalib::calib {

struct StageTiming {
  std::string stage;
  double seconds = 0.0;
};

}  // namespace mfcalib::calib
