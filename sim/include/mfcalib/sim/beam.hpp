#pragma once
// The divergent beam: an elliptical Gaussian footprint (core's BeamModel) sampled by N sub-rays.
//
// Sampling: a Fibonacci spiral on the unit disc whose radii go through the inverse CDF of the 2-D
// standard normal's radius (Rayleigh: rho = sqrt(-2 ln(1 - u))) over the mass inside the footprint's
// clip (BeamModel::tail_sigmas), so the N sub-rays are equal-weight, low-discrepancy samples of the
// clipped Gaussian (32 reach 2.7 sigma, 256 2.95, at the default clip of 3); each pulse rotates the spiral by a random angle drawn
// from (seed, pulse index), so edges are not always cut by the same sub-rays. The samples are then
// scaled by the footprint's 1-sigma angles along its vertical and horizontal axes.
#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "mfcalib/core/lidar_model.hpp"

namespace mfcalib::sim {

struct BeamSamplingOptions {
  int sub_rays = 32;             ///< per pulse (32 default, 256 for reference runs); 1 = central ray only
  bool rotate_per_pulse = true;  ///< random rotation of the sample spiral per pulse
  /// Share of the sub-rays on the footprint's rim, radii in [rim_sigmas, tail_sigmas], each then
  /// weighted by its stratum's energy (0: all sub-rays equal). The rim carries 12.6% of the clipped
  /// footprint's energy beyond 2 sigma, but it is where a bright surface against the sky stops being
  /// reported: half of N sub-rays there sample it as finely as 4N equal ones would.
  double rim_share = 0.0;
  double rim_sigmas = 2.0;
  void check() const;            ///< sub_rays in [1, 4096], rim_share in [0, 0.9], rim_sigmas in (0, tail)
};

/// One sub-ray: angular offsets from the central ray (radians) along the footprint's vertical and
/// horizontal axes, and its share of the pulse energy (the weights sum to 1).
struct SubRayOffset {
  double along_vertical = 0.0;
  double along_horizontal = 0.0;
  double weight = 0.0;
};

class BeamSampler {
 public:
  BeamSampler(const BeamModel& beam, const BeamSamplingOptions& options);
  int size() const { return static_cast<int>(unit_.size()); }
  const BeamModel& beam() const { return beam_; }
  /// Sub-ray i unrotated, in footprint sigmas (vertical, horizontal), and its share of the energy.
  const Eigen::Vector2d& unitOffset(int i) const { return unit_[static_cast<std::size_t>(i)]; }
  double weight(int i) const { return weight_[static_cast<std::size_t>(i)]; }
  /// Index of the first rim sub-ray (size() when the sampler has no rim): [0, rimBegin()) are the
  /// core's equal-probability strata, [rimBegin(), size()) the rim's.
  int rimBegin() const { return rim_begin_; }

  /// The offsets of pulse `pulse_index` (size() of them) into `out`.
  void offsets(std::uint64_t seed, std::uint64_t pulse_index, SubRayOffset* out) const;

  /// Unit footprint axes for a central direction d (LiDAR frame): `vertical` lies in the plane of
  /// d and z (elevation direction, towards +z), `horizontal` = vertical x d; both then turned by the
  /// beam's orientation about d. Falls back to the x axis as "up" when d is parallel to z.
  void axes(const Eigen::Vector3d& d, Eigen::Vector3d* vertical, Eigen::Vector3d* horizontal) const;

  /// The pulse's rotation of the spiral (cos, sin of its angle; 1, 0 when it does not turn).
  void rotation(std::uint64_t seed, std::uint64_t pulse_index, double* c, double* s) const;

  /// Sub-ray unit directions and weights for central direction d (LiDAR frame).
  void directions(const Eigen::Vector3d& d, std::uint64_t seed, std::uint64_t pulse_index,
                  Eigen::Vector3d* dirs, double* weights) const;
  /// The same for the sub-rays which[0..count): dirs[j] is sub-ray which[j]'s direction, bit for
  /// bit what directions() gives it (edge refinement traces them batch by batch).
  void directionsOf(const Eigen::Vector3d& d, std::uint64_t seed, std::uint64_t pulse_index, const int* which,
                    int count, Eigen::Vector3d* dirs) const;

 private:
  BeamModel beam_;
  BeamSamplingOptions options_;
  std::vector<Eigen::Vector2d> unit_;  // standard-normal samples (vertical, horizontal), unrotated
  std::vector<double> weight_;         // their shares of the pulse energy (sum 1)
  double sigma_v_ = 0.0, sigma_h_ = 0.0, cos_o_ = 1.0, sin_o_ = 0.0;
  int rim_begin_ = 0;

  /// Unit directions of the rotated, scaled offsets offs[0..count) about d (axes v, h).
  static void directionsFromOffsets(const Eigen::Vector3d& d, const Eigen::Vector3d& v, const Eigen::Vector3d& h,
                                    const SubRayOffset* offs, std::size_t count, Eigen::Vector3d* dirs);
};

}  // namespace mfcalib::sim
