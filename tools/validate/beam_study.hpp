#pragma once
// The beam-bias study: how far inflation pushes depth-discontinuous edges beyond the true edge,
// measured from the simulator's per-point labels and the exact scene geometry, next to the offset
// the calibrator's beam model predicts for the same points.
//
// Measurement, per inflation point (label 1, attributed to object o): its central ray misses o (or
// hits o farther away), yet the echo reports o's range. Bisect on the angle between that ray and the
// nearest true-surface point of o (label 0) for a direction at which the central ray stops hitting
// o, then find the perpendicular distance to the edge and its normal (the distance back to o along
// 16 directions, fitted by the straight-edge law 1/t = cos(theta - n) / d): that distance times the
// range is the point's inflation offset (metres, perpendicular to the ray), the normal its outward
// direction. The prediction gets the two surfaces as the footprint centred on the edge sees them
// (beam_surfaces.hpp).
//
// Per bin, what is compared. The prediction e is where the foreground stops being reported; the
// inflation points of an edge lie between the true edge and there, so for pulses placed evenly
// across the band their offsets are spread over [0, e] and twice their mean estimates e. The
// rosette does not place them evenly at that scale (pulse_density.hpp): given the pattern's pulse
// density, each point is weighted by its inverse, and twice the weighted mean is the estimate. A bin mixes edges, edge k having a (weighted) number of points proportional to its length times
// e_k; the predictions of the same points, with the same weights, weight each e_k the same way, so mean(predicted) against
// 2 x mean(measured) compares like with like. A quantile does not: the q-quantile of the
// predictions is a point value (the most inflated edges of the bin), that of the offsets a fraction
// of the band; it is reported too, for reference.
#include <Eigen/Core>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "mfcalib/calib/registration/beam_correction.hpp"
#include "mfcalib/core/point_cloud.hpp"
#include "mfcalib/core/se3.hpp"
#include "mfcalib/sim/ray_caster.hpp"
#include "validate/pulse_density.hpp"

namespace mfcalib::validate {

struct BeamStudyOptions {
  double range_bin_m = 2.0;          ///< width of the range bins
  int orientation_bins = 3;          ///< bins of the outward direction's angle from the footprint's vertical axis, over [0, 90] deg
  double quantile = 0.95;            ///< the reference quantile a bin also reports
  int min_points_per_bin = 20;
  int large_bin_points = 100;        ///< bins of at least this many points are the ones the target is judged on
  double target_ratio_error = 0.2;   ///< the issue's target: |predicted/measured - 1| at most this
  int max_points = 200000;           ///< cap on inflation points examined (evenly subsampled)
  /// Only points whose central ray finds nothing, or a background farther than the foreground by
  /// max(min_jump_m, min_jump_relative x range), count: the depth jumps the calibrator's extractor
  /// sees (its defaults). A point whose ray ends on a neighbouring part at the same depth (a lamp
  /// post's arm) is not inflated across a depth edge.
  double min_jump_m = 0.15;
  double min_jump_relative = 0.01;
  /// The prediction is for a straight edge. Where the distances back onto the foreground stray from
  /// one straight edge's law by more than this (RMS of 1/t relative to 1/d: a corner, a bar's end,
  /// a curve tighter than the footprint), the point is counted as a corner point, not binned.
  double max_edge_misfit = 0.05;
  double pulse_width_ns = 4.0;       ///< the LiDAR model's pulse FWHM: the echo's width in range (beam_surfaces.hpp)
  /// A bin is weighted by pulse density when at least this fraction of its points has a known one
  /// (the others are left out of it); otherwise all its points weigh the same.
  double min_weighted_fraction = 0.99;
  void check() const;
};

struct BeamSample {
  Eigen::Vector3d point = Eigen::Vector3d::Zero();  ///< the inflation point (noise-free, LiDAR frame)
  std::uint32_t object = 0;            ///< the object its echo reports
  double range_m = 0;
  double angle_from_vertical_deg = 0;  ///< of the outward direction, in [0, 90]
  double measured_m = 0;               ///< inflation offset from geometry
  double predicted_m = 0;              ///< calibrator's predictedInflation() for these surfaces
  /// The scan pattern's pulses per square degree at the point, in a window narrow across its edge
  /// (0: unknown, no pulse density given or too few pulses); the point's weight is its inverse.
  double pulse_density_per_deg2 = 0;
  calib::EdgeSurfaces surfaces;        ///< foreground and background at the edge, from the geometry
};

struct BeamBin {
  double range_lo_m = 0, range_hi_m = 0;
  double angle_lo_deg = 0, angle_hi_deg = 0;
  int points = 0;
  /// The points were weighted by the inverse pulse density: given, and known (PulseDensity::density
  /// > 0) for at least min_weighted_fraction of the bin's points; otherwise all weigh the same.
  bool weighted = false;
  int unweighted_points = 0;  ///< of a weighted bin, the points without a known density, left out of it
  double measured_m = 0;    ///< 2 x (weighted) mean measured offset: the inflation width (see above)
  /// Standard error of measured_m from the offsets' own spread, 2 sqrt(sum w^2 (x - mean)^2) / sum w
  /// (unweighted, 2 sd / sqrt(n); for offsets spread evenly over [0, e] that is e / sqrt(3 n): 5% of
  /// it on 137 points), so a bin's ratio can be read against the scatter of its estimate.
  double measured_se_m = 0;
  double predicted_m = 0;   ///< (weighted) mean predicted inflation of the same points
  double measured_quantile_m = 0;   ///< reference: the options' quantile of the measured offsets ...
  double predicted_quantile_m = 0;  ///< ... and of the predictions
  double ratio() const { return measured_m > 0 ? predicted_m / measured_m : 0.0; }
  /// One standard error of ratio(), from measured_se_m (the predictions are exact for their points).
  double ratioSe() const { return measured_m > 0 ? ratio() * measured_se_m / measured_m : 0.0; }
};

struct BeamStudyResult {
  std::vector<BeamSample> samples;
  std::vector<BeamBin> bins;  ///< only bins with at least min_points_per_bin
  int inflation_points = 0;   ///< in the cloud
  int measured_points = 0;    ///< for which the edge was found, on a straight edge (binned)
  int corner_points = 0;      ///< edge found, but not straight within the footprint (max_edge_misfit)
  double worst_ratio_error = 0;  ///< max |predicted/measured - 1| over bins
  double worst_large_ratio_error = 0;  ///< the same over bins of at least large_bin_points
  int large_bins = 0;                  ///< bins of at least large_bin_points
  int large_bins_on_target = 0;        ///< of those, within target_ratio_error
};

/// `cloud` is the simulator's output (LiDAR frame, fields label, x0 y0 z0, object); `caster` the
/// scene it was simulated from; T_world_lidar the LiDAR pose used. `density`: the pulses of the scan
/// that made the cloud (pulse_density.hpp), to weight each point by; null weights all points alike
/// (right only for a pattern that is even at the scale of the inflation band).
BeamStudyResult measureInflation(const PointCloud& cloud, const sim::RayCaster& caster, const Isometry3d& T_world_lidar,
                                 const BeamModel& beam, const calib::BeamCorrectionOptions& prediction,
                                 const BeamStudyOptions& options, const PulseDensity* density = nullptr);

/// Markdown table of the bins.
std::string beamBinsMarkdown(const BeamStudyResult& r);
/// One CSV row per measured sample (object, range, outward angle, measured and predicted offset,
/// the surfaces the prediction used), so the study can be re-binned and re-plotted.
/// `object_names` (the scene's, indexed by object id) adds each sample's object name.
std::string beamSamplesCsv(const BeamStudyResult& r, const std::vector<std::string>& object_names = {});
/// One CSV row per bin (the table's columns, in metres): what the report's figure of measured
/// against predicted offset is drawn from (figures.hpp).
std::string beamBinsCsv(const BeamStudyResult& r);

}  // namespace mfcalib::validate
