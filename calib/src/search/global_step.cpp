// The global step's rotation hypotheses (global_step.hpp).
#include "mfcalib/calib/search/global_step.hpp"

#include <cmath>

#include "mfcalib/core/error.hpp"

namespace mfcalib::calib {

void GlobalStepOptions::check() const {
  if (!(rotation_deg >= 0.0 && rotation_deg <= 15.0)) throw Error("global_step: rotation_deg must be in [0, 15]");
  if (!(min_z >= 0.0 && min_z <= 10.0)) throw Error("global_step: min_z must be in [0, 10]");
  if (rounds < 0 || rounds > 10) throw Error("global_step: rounds must be in [0, 10]");
  if (!(below_fraction >= 0.0 && below_fraction <= 1.0)) throw Error("global_step: below_fraction must be in [0, 1]");
}

std::vector<Isometry3d> rotationHypotheses(const Isometry3d& best, const GlobalStepOptions& o) {
  std::vector<Isometry3d> out;
  if (!(o.rotation_deg > 0.0)) return out;
  for (double angle : {o.rotation_deg / 3.0, o.rotation_deg})
    for (int axis = 0; axis < 3; ++axis)
      for (int sign : {-1, +1}) {
        Vector6d d = Vector6d::Zero();
        d[axis] = sign * angle * M_PI / 180.0;
        out.push_back(boxplus(best, d));
      }
  return out;
}

}  // namespace mfcalib::calib
