#pragma once
// Shared offsets of neighbouring matches. Eq. 9 treats every point-to-line residual as independent
// noise, but the matches along one piece of edge share their error: a plane-plane intersection whose
// two faces look alike in the image is matched to the nearest other edge (a silhouette, a texture
// line) and every point of it lies 1.5-3 px off at the true pose; a whole depth edge can sit a pixel
// off where the beam model's echo guess is wrong. Hundreds of points then pull the pose by
// centimetres together (measured on population captures: one such group of lines moved a facade's
// pose 2 cm). After each solve at the final match distance, the matches are grouped by camera, edge
// type, image cell of their line point q and line orientation; a group whose mean residual at the
// solved pose is still far from zero is an offset the pose cannot explain, and the next round
// down-weights its residuals with a Cauchy weight of that mean:  sigma_i' = sigma_i sqrt(1 + (m_g/c)^2).
#include <cstddef>
#include <cstdint>
#include <unordered_map>
#include <vector>

#include "mfcalib/calib/common/edge_types.hpp"
#include "mfcalib/calib/registration/solver.hpp"

namespace mfcalib::calib {

struct GroupOffsetOptions {
  /// 16, 24, 40 and 64 px tried on development populations (tuning seeds 1-20 and a retired
  /// evaluation set's 44 Livox captures): accepted within 0.1 deg / 1 cm 21, 23, 25 and 23 of 44
  /// against 19 without; 40 was then judged on a fresh evaluation population (docs/validation.md).
  double cell_px = 40.0;          ///< image cell of a group; 0: off
  double scale_px = 1.0;          ///< c: a group whose mean residual is c gets half the weight
  std::size_t min_members = 5;    ///< smaller groups keep their weight (their mean is noise)
  void check() const;
  template <class V>
  void visit(V& v) {
    v.option("cell_px", cell_px, "px", "matches of one camera, edge type, image cell and line orientation form a group (0: off)");
    v.option("scale_px", scale_px, "px", "a group whose mean residual at the solved pose is this gets half the weight (Cauchy)");
    v.option("min_members", min_members, "matches", "groups with fewer matches keep their weight");
  }
};

/// Per group key, the weight of its residuals in the next round (absent: 1).
using GroupWeights = std::unordered_map<std::int64_t, double>;

/// The group of a match: camera, edge type, cell of q, and the orientation of the line normal n in
/// four bins over 180 deg. `sign` gets +1 or -1: the normal's sign made canonical, so that residuals
/// of one line add up whatever sign each match's fitted normal took.
std::int64_t groupKey(int camera, EdgeType type, const Eigen::Vector2d& q, const Eigen::Vector2d& n, double cell_px,
                      double* sign);

/// The weights from the residuals z (pixels, at the solved pose; NaN: skipped) of `residuals`,
/// whose group keys and signs are `keys` and `signs`.
GroupWeights groupOffsetWeights(const std::vector<double>& z, const std::vector<std::int64_t>& keys,
                                const std::vector<double>& signs, const GroupOffsetOptions& options);

}  // namespace mfcalib::calib
