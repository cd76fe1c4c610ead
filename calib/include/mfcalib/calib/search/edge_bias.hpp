#pragma once
// The pose error that systematic edge-position errors cause, as a covariance to add to the
// Hessian's. Eq. (7)'s covariance assumes every residual's error is independent noise; the errors
// that remain at the right pose are not: a Canny edge sits a fraction of a pixel off the physical
// edge on the side its blur and exposure push it to, the beam model leaves part of the inflation of
// a depth-discontinuous edge, a plane intersection inherits its planes' fit. Such errors are shared
// by every edge point of one type and, more strongly, of one structure, so they do not average out
// with more points, and the Hessian's 1-sigma shrinks while the error does not (population runs:
// accepted 3-4 Hessian sigmas off). The model: each edge type of each camera shifts by one random
// 2D offset of `type_shift_px` RMS per axis, and each image region cell of each type by another of
// `region_shift_px`; their effect through the least-squares solution is
//   Cov = H^-1 (sum_groups beta_g^2 A_g A_g^T) H^-1,   A_g = sum_{i in g} w_i g_i n_i^T / sigma_i,
// with g_i the whitened Jacobian row, w_i its robust weight and n_i the line normal.
#include <vector>

#include "mfcalib/calib/common/edge_types.hpp"
#include "mfcalib/calib/common/options.hpp"
#include "mfcalib/calib/registration/solver.hpp"
#include "mfcalib/core/se3.hpp"

namespace mfcalib::calib {

// The defaults are the smallest pair that covered the error of the development populations'
// accepted runs (docs/validation.md, "Does the 1-sigma cover the error"): without them 11 of 28
// within 2 sigma on every axis, with them 27 (the other one a wrong pose, no sigma covers).
struct EdgeBiasOptions {
  /// One shift per edge type and camera (what the whole edge set of a type shares).
  double type_shift_px = 0.3;
  /// One shift per image region cell and edge type (what one structure's edges share).
  double region_shift_px = 1.0;
  double region_cell_px = 160.0;
  void check() const;
  template <class V>
  void visit(V& v) {
    v.option("type_shift_px", type_shift_px, "px",
             "RMS per axis of the systematic shift every edge of one type shares, added to the reported 1-sigma (0: off)");
    v.option("region_shift_px", region_shift_px, "px",
             "RMS per axis of the systematic shift the edges of one image region cell and type share (0: off)");
    v.option("region_cell_px", region_cell_px, "px", "the region cells' size");
  }
};

/// Cov of the tangent (rotation rad, translation m) that the shifts cause. `rows` are the
/// residuals' whitened Jacobian rows (tangentRows), `types` their edge types. Zero when both
/// shifts are 0.
Matrix6d edgeBiasCovariance(const std::vector<LineResidual>& residuals, const std::vector<TangentRow>& rows,
                            const std::vector<EdgeType>& types, const EdgeBiasOptions& options);

}  // namespace mfcalib::calib
