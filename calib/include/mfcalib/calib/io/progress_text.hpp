#pragma once
// The words of the progress events (common/progress.hpp): one line per event, as `mfcalib
// calibrate` prints them and the validation suite's trial logs keep them.
#include <string>

#include "mfcalib/calib/common/progress.hpp"

namespace mfcalib::calib {

std::string describe(const ProgressEvent& event);

/// A ProgressFn that hands each event's line to `sink`.
ProgressFn progressLines(std::function<void(const std::string&)> sink);

}  // namespace mfcalib::calib
