#pragma once
// Private: the probe step after the fine stage. A scene with long parallel edges (a corridor) has a
// valley of poses along its weakest direction, and a start on the wrong side of it settles in a
// wrong basin that explains most edges (measured on the corridor: 72% of them matched 0.93 deg /
// 15 cm off, against 80% at the truth) with a tight Hessian. The probe restarts the fine stage
// from the best pose moved both ways along the direction its data hold least firmly; a probe that
// explains more edges wins, one that explains about as many elsewhere makes the run ambiguous.
#include <vector>

#include "mfcalib/calib/registration/fine_stage.hpp"

namespace mfcalib::calib {

/// The two probe starts around `best` (empty when probing is off or the Hessian is unusable): the
/// weakest direction of the Hessian in bound-scaled units (max_sigma_rotation_deg,
/// max_sigma_translation_cm), scaled so that its translation reaches probe_translation_cm or its
/// rotation probe_rotation_deg, whichever comes first.
std::vector<Isometry3d> probeStarts(const FineOutcome& best, const std::vector<CameraModel>& cameras,
                                    const CalibratorOptions& options);

/// The global step's starts around `best` (empty when off): best turned about each camera axis,
/// both ways, by global_rotation_deg and by a third of it (left perturbations, so the image moves
/// alike at every depth): 12 starts. The coarse stage and the fine stage are local: on a zebra
/// crossing a rotation 2.5-3 deg off scores as well as the right one, and on one sweep of road-b
/// three of ten starts settled 0.5-1.2 deg away from where the other seven agree. Each start is
/// refined by the fine stage and the run choice keeps the best (run_choice.hpp).
std::vector<Isometry3d> rotationHypotheses(const Isometry3d& best, const CalibratorOptions& options);

}  // namespace mfcalib::calib
