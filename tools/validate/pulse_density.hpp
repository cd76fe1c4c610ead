#pragma once
// The scan pattern's own pulse density, for the beam study's estimator (beam_study.hpp).
//
// Why: the study estimates an edge's inflation width e from where its inflation points lie, as twice
// their mean offset. That assumes the pulses fall evenly across the band [0, e]. A Livox rosette
// does not fill its field evenly even after 30 s: on office's desk top (4.4 m, Avia, 30 s) the
// pulses' elevation profile has bands of +-20-30% about a 0.26 deg period, and the 3 mm strip just
// beyond the desk's edge holds 46 pulses where its neighbours hold 27 on average. Inflation points
// then crowd near the edge and twice their mean read 3.4 mm where pulses fired evenly across the
// same edge (tools/bench/bench_pulse_sweep) give 4.8-5.8 mm. Weighting each point by the inverse of
// the pulse density at its own direction (importance weighting) removes the pattern from the
// estimate: sum w x / sum w is then the mean offset that evenly placed pulses would give.
//
// The density is counted from the pattern itself, pulse by pulse, not from the cloud: pulses that
// return nothing (beyond an edge against the sky) are not in the cloud but still decide where the
// inflation points can lie.
#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "mfcalib/sim/scan_pattern.hpp"

namespace mfcalib::validate {

struct PulseDensityOptions {
  double cell_deg = 0.1;         ///< azimuth x elevation cell of the index (degrees)
  /// The counting window around a direction: a rectangle in the tangent plane, narrow across the
  /// edge (so the density is the one at the point's own offset) and long along it (for counts).
  double half_across_deg = 0.01;   ///< half width across the edge (degrees)
  double half_along_deg = 0.1;     ///< initial half length along the edge (degrees) ...
  double max_half_along_deg = 1.6; ///< ... doubled up to this until the window holds min_count pulses
  int min_count = 32;
  void check() const;
};

/// Every valid pulse of [first, first + count) of a pattern, indexed by direction.
class PulseDensity {
 public:
  PulseDensity(const sim::ScanPattern& pattern, std::uint64_t first, std::uint64_t count,
               const PulseDensityOptions& options = {});

  std::size_t pulses() const { return dirs_.size(); }

  /// Pulses per steradian around unit direction u, counted in the window whose narrow side lies
  /// along `across` (a unit vector perpendicular to u: the edge's outward normal). The window grows
  /// along the edge until it holds min_count pulses; 0 (unknown) when even the longest does not.
  double density(const Eigen::Vector3d& u, const Eigen::Vector3d& across) const;

 private:
  int count(const Eigen::Vector3d& u, const Eigen::Vector3d& across, const Eigen::Vector3d& along, double h,
            double a) const;

  PulseDensityOptions options_;
  double cell_ = 0.0;           // radians
  int az0_ = 0, el0_ = 0, n_az_ = 0, n_el_ = 0;
  std::vector<std::uint32_t> start_;    // per cell, into dirs_ (n_az_ * n_el_ + 1)
  std::vector<Eigen::Vector3f> dirs_;   // sorted by cell
};

}  // namespace mfcalib::validate
