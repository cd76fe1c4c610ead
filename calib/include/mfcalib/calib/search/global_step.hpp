#pragma once
// The global step's starts. The coarse stage and the fine stage are local: on a zebra crossing a
// rotation 2.5-3 deg off scores as well as the right one, and on one sweep of road-b three of ten
// starts settled 0.5-1.2 deg away from where the other seven agree. The step restarts the fine
// stage from the best pose turned about each camera axis, and again from a better pose when one
// turns up; a restart replaces the best only when it matches significantly more points on the same
// points (run_choice.hpp, pairedMatchZ), otherwise it stays a rival.
#include <vector>

#include "mfcalib/calib/common/options.hpp"
#include "mfcalib/core/se3.hpp"

namespace mfcalib::calib {

struct GlobalStepOptions {
  double rotation_deg = 1.5;
  int rounds = 2;
  /// The right pose of most 30 s Livox captures matches more (0.78-0.87) and skips the step; each
  /// restart costs a fine-stage run, about 0.1-0.2 s there.
  double below_fraction = 0.75;
  double min_z = 2.0;
  void check() const;
  template <class V>
  void visit(V& v) {
    v.option("rotation_deg", rotation_deg, "deg",
             "restarts from the best pose turned this far, and a third as far, about each camera axis, both ways (0: off)");
    v.option("rounds", rounds, "rounds", "repeated from a better pose when one is found, this many times at most");
    v.option("below_fraction", below_fraction, "", "only when the best run so far matched under this fraction of the visible edge points");
    v.option("min_z", min_z, "z", "a restart replaces the best pose only when it matches more points by this paired z");
  }
};

/// The global step's starts around `best` (empty when off): best turned about each camera axis,
/// both ways, by rotation_deg and by a third of it (left perturbations, so the image moves alike at
/// every depth): 12 starts.
std::vector<Isometry3d> rotationHypotheses(const Isometry3d& best, const GlobalStepOptions& options);

}  // namespace mfcalib::calib
