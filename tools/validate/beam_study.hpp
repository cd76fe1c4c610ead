#pragma once
// The beam-bias study: how far inflation pushes depth-discontinuous edges beyond the true edge,
// measured from the simulator's per-point labels and the exact scene geometry, next to the offset
// the calibrator's beam model predicts for the same points.
//
// Measurement, per inflation point (label 1, attributed to object o): its central ray misses o (or
// hits o farther away), yet the echo reports o's range. Bisect on the angle between that ray and the
// nearest true-surface point of o (label 0) for the exact direction at which the central ray stops
// hitting o: the angular offset times the range is the point's inflation (metres, perpendicular
// to the ray), and the bisection direction is its outward direction.
#include <Eigen/Core>
#include <filesystem>
#include <string>
#include <vector>

#include "mfcalib/calib/beam_correction.hpp"
#include "mfcalib/core/point_cloud.hpp"
#include "mfcalib/core/se3.hpp"
#include "mfcalib/sim/ray_caster.hpp"

namespace mfcalib::validate {

struct BeamStudyOptions {
  double range_bin_m = 2.0;          ///< width of the range bins
  int orientation_bins = 3;          ///< bins of the outward direction's angle from the footprint's vertical axis, over [0, 90] deg
  double quantile = 0.95;            ///< which quantile of the offsets a bin reports (the extracted edge is near the outermost points)
  int min_points_per_bin = 20;
  int max_points = 200000;           ///< cap on inflation points examined (evenly subsampled)
  void check() const;
};

struct BeamSample {
  double range_m = 0;
  double angle_from_vertical_deg = 0;  ///< of the outward direction, in [0, 90]
  double measured_m = 0;               ///< inflation offset from geometry
  double predicted_m = 0;              ///< calibrator's predictedInflation()
};

struct BeamBin {
  double range_lo_m = 0, range_hi_m = 0;
  double angle_lo_deg = 0, angle_hi_deg = 0;
  int points = 0;
  double measured_m = 0;   ///< quantile of measured offsets
  double predicted_m = 0;  ///< the same quantile of predicted offsets
  double ratio() const { return measured_m > 0 ? predicted_m / measured_m : 0.0; }
};

struct BeamStudyResult {
  std::vector<BeamSample> samples;
  std::vector<BeamBin> bins;  ///< only bins with at least min_points_per_bin
  int inflation_points = 0;   ///< in the cloud
  int measured_points = 0;    ///< for which the edge was found
  double worst_ratio_error = 0;  ///< max |predicted/measured - 1| over bins
};

/// `cloud` is the simulator's output (LiDAR frame, fields label, x0 y0 z0, object); `caster` the
/// scene it was simulated from; T_world_lidar the LiDAR pose used.
BeamStudyResult measureInflation(const PointCloud& cloud, const sim::RayCaster& caster, const Isometry3d& T_world_lidar,
                                 const BeamModel& beam, const calib::BeamCorrectionOptions& prediction,
                                 const BeamStudyOptions& options);

/// Markdown table of the bins.
std::string beamBinsMarkdown(const BeamStudyResult& r);
/// Plot: measured and predicted offset against range, one series pair per orientation bin.
void writeBeamPlot(const std::filesystem::path& file, const BeamStudyResult& r, const std::string& title);

}  // namespace mfcalib::validate
