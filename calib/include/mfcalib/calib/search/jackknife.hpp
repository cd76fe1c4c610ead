#pragma once
// Spread of the estimate under leave-one-region-out re-solves (a spatial jackknife). The Hessian
// covariance assumes independent, unbiased residuals; real edge sets are neither: a few structures
// can pull the pose along a weakly held direction and the Hessian still reports millimetres
// (measured: street/open runs 5-10 cm off with a 1-sigma < 1 cm). Dropping one group of image
// regions at a time and re-solving from the final pose shows how much the answer depends on which
// structures are in view; that spread bounds the systematic part the Hessian cannot see.
#include <vector>

#include "mfcalib/calib/common/options.hpp"
#include "mfcalib/calib/registration/solver.hpp"
#include "mfcalib/core/camera_model.hpp"
#include "mfcalib/core/se3.hpp"

namespace mfcalib::calib {

struct JackknifeOptions {
  int groups = 4;
  double cell_px = 160.0;
  void check() const;
  template <class V>
  void visit(V& v) {
    v.option("groups", groups, "groups", "leave-one-region-group-out re-solves for the verdict (0 or 1: off)");
    v.option("cell_px", cell_px, "px", "image regions are square cells of this size, dealt to the groups in turn");
  }
};

struct JackknifeResult {
  bool computed = false;
  Matrix6d covariance = Matrix6d::Zero();  ///< (G-1)/G sum (x_g - mean)(x_g - mean)^T in the Eq. (7) tangent
  int solves = 0;
};

/// Re-solves with each group of regions left out, from T_final; residuals keep their noise weights.
JackknifeResult regionJackknife(const std::vector<LineResidual>& residuals, const std::vector<CameraModel>& cameras,
                                const Isometry3d& T_final, const SolverOptions& solver, const JackknifeOptions& options);

}  // namespace mfcalib::calib
