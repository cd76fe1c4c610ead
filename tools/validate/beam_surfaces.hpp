#pragma once
// The beam study's side of the echo model: the two surfaces at an edge as the LiDAR's footprint sees
// them, from the exact scene geometry, in the form the calibrator's model takes (calib::EdgeSurfaces).
//
// The model compares f A_fg with (1 - f) A_bg, A being the echo amplitude per unit of footprint on a
// surface. At a flat edge A is the surface's reflectivity cos(incidence) / range^2; at a curved
// silhouette (a pipe, a chair leg) the incidence goes to grazing at the edge itself, so the value at
// the edge point is far too dark. Hence the footprint is sampled (a Gaussian-weighted grid of ray
// casts centred on the edge): A_fg is the weighted mean over the sub-rays on the foreground (the
// foreground object, or anything within fg_tolerance_m of its range at the edge: one echo), A_bg
// from the others (below), the background range that echo's mean range.
//
// A is the echo's peak, not its energy: sub-rays spread in range (a floor seen at grazing incidence
// behind the edge) widen the echo and lower its peak, which is what the strongest-return choice
// compares and what the reflectivity byte the calibrator reads reports: the peak of the sampled
// returns' waveform (each a Gaussian pulse of the pulse's range sigma, as the simulator forms it).
// Background hits
// split into echoes by range; the strongest competes, and sub-rays into the sky count in the
// background's share of the footprint without adding energy.
#include <Eigen/Core>
#include <cstdint>

#include "mfcalib/calib/registration/beam_correction.hpp"
#include "mfcalib/core/lidar_model.hpp"
#include "mfcalib/core/se3.hpp"
#include "mfcalib/sim/ray_caster.hpp"

namespace mfcalib::validate {

struct FootprintSamplingOptions {
  /// Grid of (2n)^2 sub-rays (cell midpoints) along the footprint's axes, over +-tail_sigmas (the
  /// beam's clip, BeamModel::tail_sigmas) along each axis.
  int half_steps = 6;
  /// With the edge's outward direction given, the grid is aligned with the edge instead: fine
  /// across it, where the surfaces change (a board's top face is a sliver 0.2-0.3 sigma wide in the
  /// scan, which a 0.5 sigma grid samples on some rows and not on others), coarse along it.
  int across_half_steps = 30;   ///< 0.1 sigma across the edge at the default extent
  int along_half_steps = 4;
  double retro_gain = 20.0;     ///< retroreflector energy gain (the simulator's retro_gain)
  double fg_tolerance_m = 0.3;  ///< half the Avia's pulse resolution: nearer hits merge into the fg echo
  double range_sigma_m = 0.2548;  ///< the pulse's range sigma, c tau / 2 / 2.3548 (Avia: tau = 4 ns FWHM)
  double echo_gap_sigmas = 3.0;   ///< background hits farther apart in range than this many range sigmas are separate echoes
  int end_iterations = 12;        ///< predictAtEdge: footprint samplings spent finding where the inflation ends
  void check() const;
};

/// Surfaces at the edge crossed by the LiDAR-frame direction `edge_dir` (unit), the foreground being
/// object `fg_object`. fg range and reflectivity come back in `*fg_range_m` and the result's
/// fg_reflectivity (= A_fg fg_range^2); bg_absent when no sub-ray off the foreground hits anything.
/// Returns false when no sub-ray hits the foreground. `outward` (LiDAR frame; zero: unknown) aligns
/// the grid with the edge (across_half_steps, along_half_steps).
bool footprintSurfaces(const sim::RayCaster& caster, const Isometry3d& T_world_lidar, const Eigen::Vector3d& edge_dir,
                       std::uint32_t fg_object, const BeamModel& beam, const FootprintSamplingOptions& options,
                       calib::EdgeSurfaces* surfaces, double* fg_range_m,
                       const Eigen::Vector3d& outward = Eigen::Vector3d::Zero());

/// The echo model's prediction at an edge, from the surfaces as the pulse at the end of the inflation
/// sees them: the inflation e such that the model, given the surfaces sampled by a footprint centred
/// e beyond the edge along `outward`, predicts e again. The model's condition (the foreground's echo
/// against the background's and the threshold) then holds the amplitudes of the pulse it is about:
/// where the foreground darkens toward its silhouette (a crate's lid seen at grazing incidence behind
/// its bright front face), the footprint centred on the edge averages in surfaces the last pulses do
/// not see. Found by bisection on e (regula falsi): the plain iteration e <- model(e) swings between
/// 1.6 and 1.95 sigma there, the bright face's share of the footprint changing fast with e.
struct EdgePrediction {
  double inflation_m = 0.0;     ///< calib::predictedInflation, signed (negative = erosion)
  calib::EdgeSurfaces surfaces;  ///< as sampled at the last footprint centre
  double fg_range_m = 0.0;
  int refinements = 0;          ///< footprint samplings off the edge that found the foreground (0..end_iterations)
  bool bracketed = false;       ///< the fixed point was bracketed (else: the edge-centred prediction)
};
bool predictAtEdge(const sim::RayCaster& caster, const Isometry3d& T_world_lidar, const Eigen::Vector3d& edge_dir,
                   const Eigen::Vector3d& outward, const Eigen::Vector3d& ray, std::uint32_t fg_object,
                   const BeamModel& beam, const FootprintSamplingOptions& options,
                   const calib::BeamCorrectionOptions& prediction, EdgePrediction* out);

}  // namespace mfcalib::validate
