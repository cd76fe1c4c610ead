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
  /// A beam-scene start whose coarse stage left it 0.41 deg / 16.8 cm off (the forward
  /// translation, weak) came back to that basin from probes 15 and 17 cm away and reached the
  /// truth from 25 cm.
  double translation_cm = 25.0;
  double rotation_deg = 2.0;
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
