#pragma once
// The probe step after the fine stage. A scene with long parallel edges (a corridor) has a valley of
// poses along its weakest direction, and a start on the wrong side of it settles in a wrong basin
// that explains most edges (measured on the corridor: 72% of them matched 0.93 deg / 15 cm off,
// against 80% at the truth) with a tight Hessian. The probe restarts the fine stage from the best
// pose moved both ways along the direction its data hold least firmly; a probe that explains more
// edges wins, one that explains about as many elsewhere makes the run ambiguous.
#include <vector>

#include "mfcalib/calib/common/options.hpp"
#include "mfcalib/calib/registration/fine_stage.hpp"
#include "mfcalib/calib/search/sigma_bounds.hpp"

namespace mfcalib::calib {

struct ProbeOptions {
  /// Off by default: on the scene populations and the bundled scenes, from 5 deg / 10 cm and
  /// 10 deg / 30 cm, no run converges with the probe that does not without it, and it made one
  /// false accept (docs/validation.md, rules on and off). 25 cm / 2 deg is the length it was
  /// built with (a beam-scene start left 16.8 cm off along its weak forward translation reached
  /// the truth from a 25 cm probe).
  double translation_cm = 0.0;
  double rotation_deg = 0.0;
  void check() const;
  template <class V>
  void visit(V& v) {
    v.option("translation_cm", translation_cm, "cm",
             "the probe moves the best pose along its weakest direction until its translation reaches this (0: off) ...");
    v.option("rotation_deg", rotation_deg, "deg", "... or its rotation reaches this, whichever comes first (0: off)");
  }
};

/// The two probe starts around `best` (empty when probing is off or the Hessian is unusable): the
/// weakest direction of the Hessian in `units` (the verdict's bounds), scaled so that its
/// translation reaches translation_cm or its rotation rotation_deg, whichever comes first.
std::vector<Isometry3d> probeStarts(const FineOutcome& best, const std::vector<CameraModel>& cameras,
                                    const ProbeOptions& options, const SigmaBounds& units, const SolverOptions& solver);

}  // namespace mfcalib::calib
