#pragma once
// The verdict's 1-sigma bounds on the pose (verdict.hpp). They are also the unit system in which
// the probe step measures the Hessian's weakest direction (probe.hpp), so that a degree and a
// centimetre weigh as much as the verdict says they do.
namespace mfcalib::calib {

struct SigmaBounds {
  double rotation_deg = 0.1;
  double translation_cm = 1.0;
};

}  // namespace mfcalib::calib
