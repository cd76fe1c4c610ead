#pragma once
// The beam-bias model of Sec. III-C: a depth-discontinuous edge point extracted from the cloud lies
// beyond the true foreground edge, because a divergent beam keeps returning the foreground while part
// of its footprint still covers it ("inflation"). The paper's bias is E_i = e_i(d_i, theta) V with V the
// outward direction; we replace its circular beam by the LiDAR model's elliptical footprint, so the
// correction depends on the edge's orientation in the scan (Avia: 0.28 x 0.03 deg, about 10x larger
// across horizontal edges, whose normal is the vertical footprint axis).
//
// How far the foreground is reported beyond its edge depends on which echo the sensor reports
// (kEcho, the default). With the central ray x beyond the edge, a fraction f(x) = erfc(x / (sqrt2 s)) / 2
// of the footprint (s = range x angular sigma across the edge; for the clipped footprint P_R(x / s),
// below) is still on the foreground, whose echo
// then has amplitude f A_fg, the background's (1 - f) A_bg, where A = reflectivity cos(incidence) /
// range^2 is the full-footprint amplitude (recovered from the Livox reflectivity byte: A = I / 150 /
// range^2). In strongest-return mode the foreground is reported while f A_fg > (1 - f) A_bg, i.e. down
// to f* = A_bg / (A_fg + A_bg): e = s P_R^-1(f*) (unclipped: sqrt2 s erfcinv(2 f*)). A brighter or nearer foreground inflates, an
// equal one does not move (f* = 1/2), a brighter background erodes the foreground (e < 0). Both echoes
// must also exceed the detection threshold; in first-return (and dual) mode the threshold is all that
// ends the foreground. The footprint is the beam's Gaussian clipped at BeamModel::tail_sigmas, so
// x solves P_R(x / s) = f* (footprint_tail.hpp), not erfc: no foreground reaches beyond R sigmas. See
// calib/src/registration/beam_correction.cpp for bleeding.
#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "mfcalib/calib/common/edge_types.hpp"
#include "mfcalib/calib/common/options.hpp"
#include "mfcalib/core/lidar_model.hpp"

namespace mfcalib::calib {

enum class BeamBiasModel {
  kFootprintRadius,  ///< the paper: e = d tan(theta_along / 2), theta_along the full divergence across the edge
  kThreshold,        ///< fixed detection fraction: P_R(e / s) = f_th, s = d sigma_along (sensor-facts.md's erfc, clipped)
  kEcho,             ///< which echo wins, from the fg/bg reflectivities and ranges (default; kThreshold when unknown)
};
std::string beamBiasModelName(BeamBiasModel m);             ///< "footprint_radius", "threshold", "echo"
BeamBiasModel parseBeamBiasModel(const std::string& name);  ///< throws mfcalib::Error on unknown names

/// Which return of a pulse the LiDAR reports (the sensor's setting; Livox: strongest by default).
using mfcalib::ReturnMode;  // core/lidar_model.hpp, shared with the simulator
using mfcalib::returnModeName;
using mfcalib::parseReturnMode;

inline constexpr ChoiceNames<3> kBeamBiasModelNames{"footprint_radius", "threshold", "echo"};
inline constexpr ChoiceNames<3> kReturnModeNames{"strongest", "first", "dual"};

struct BeamCorrectionOptions {
  bool enabled = true;
  BeamBiasModel model = BeamBiasModel::kEcho;
  /// Smaller = wider inflation. Used by kThreshold, and by kEcho when the background is unknown.
  double detection_fraction = 0.1;
  /// First and dual report the foreground as long as it is detected at all, so only the detection
  /// threshold ends it.
  ReturnMode return_mode = ReturnMode::kStrongest;
  /// The threshold amplitude is 0.1 / range^2, as in the simulator (Avia: 190 m).
  double detection_range_10pct_m = 190.0;
  /// c tau / 2 (the Avia's assumed 4 ns pulse: 0.6 m). A background nearer behind the edge than this
  /// merges with the foreground into one echo (bleeding): no correction there
  /// (src/registration/beam_correction.cpp). 0: every jump is two echoes.
  double pulse_resolution_m = 0.6;
  /// Livox convention: reflectivity bytes 151..255 are log-linear above 100% diffuse up to this; the
  /// simulator's retro_gain.
  double retro_max_reflectivity = 20.0;
  /// A user-given beam (real sensors); when unset the capture's lidar_model supplies it.
  std::optional<BeamModel> beam;
  void check() const;
  template <class V>
  void visit(V& v) {
    v.option("enabled", enabled, "", "correct the beam-divergence inflation of depth-discontinuous edges (E_i of Eq. 9)");
    v.choice("model", model, kBeamBiasModelNames,
             "inflation model: the paper's footprint radius, a fixed detection threshold, or the echo that wins");
    v.option("detection_fraction", detection_fraction, "",
             "fraction of the beam energy still on the foreground when it stops being reported (threshold model)");
    v.choice("return_mode", return_mode, kReturnModeNames, "the return the LiDAR reports (echo model)");
    v.option("detection_range_10pct_m", detection_range_10pct_m, "m",
             "datasheet range at which a 10% Lambertian target is still detected (echo model)");
    v.option("pulse_resolution_m", pulse_resolution_m, "m",
             "range resolution of the pulse: a nearer background merges into one echo, not corrected (echo model)");
    v.option("retro_max_reflectivity", retro_max_reflectivity, "",
             "reflectivity of the brightest retroreflector, for reflectivity bytes 151-255 (echo model)");
    v.optionalField("divergence_vertical_deg", beam, &BeamModel::divergence_vertical_deg, "deg",
                    "the beam's full vertical divergence; giving any divergence_* overrides the LiDAR model's beam");
    v.optionalField("divergence_horizontal_deg", beam, &BeamModel::divergence_horizontal_deg, "deg",
                    "the beam's full horizontal divergence (user-given beam)");
    v.optionalField("orientation_deg", beam, &BeamModel::orientation_deg, "deg",
                    "rotation of the footprint's vertical axis about the ray (user-given beam)");
    v.optionalField("divergence_is_fwhm", beam, &BeamModel::divergence_is_fwhm, "",
                    "the divergences are full widths at half maximum (false: 1/e^2 widths) (user-given beam)");
    v.optionalField("tail_sigmas", beam, &BeamModel::tail_sigmas, "sigma",
                    "the footprint ends at this Mahalanobis radius (user-given beam)");
  }
};

/// What the echo model needs to know about an edge's two surfaces. Reflectivities are the
/// full-footprint reflectivity estimates the LiDAR reports (rho cos(incidence), 0..1 diffuse, above
/// 1 retroreflective); 0 = unknown.
struct EdgeSurfaces {
  double fg_reflectivity = 0.0;
  double bg_range = 0.0;           ///< m; 0 = unknown
  double bg_reflectivity = 0.0;
  bool bg_absent = false;          ///< nothing behind the edge within range (sky): only the threshold ends the fg
};

/// Reflectivity estimate (rho cos(incidence)) from a Livox reflectivity byte (0..150 diffuse, 151..255
/// retroreflective, log-linear up to options.retro_max_reflectivity).
double reflectivityFromByte(double byte, const BeamCorrectionOptions& options);

/// The surfaces of a depth-discontinuous point (its fg_intensity, bg_range, bg_intensity).
EdgeSurfaces edgeSurfaces(const LidarEdgePoint& p, const BeamCorrectionOptions& options);

/// Angular 1-sigma of the footprint (radians) across an edge, i.e. along `outward` (a direction
/// perpendicular to the ray; its component along the ray is ignored). `ray` points from the LiDAR
/// origin to the point. The footprint's vertical axis lies in the plane of the ray and the LiDAR z
/// axis, rotated by beam.orientation_deg about the ray (right-handed about `ray`).
double beamSigmaAcross(const Eigen::Vector3d& ray, const Eigen::Vector3d& outward, const BeamModel& beam);

/// Footprint fraction on the foreground at which the foreground stops being reported (kEcho), or
/// detection_fraction when the surfaces are unknown. In (0, 1); above 0.5 the edge erodes.
double foregroundEndFraction(double range, const EdgeSurfaces& surfaces, const BeamCorrectionOptions& options);

/// Predicted inflation width (metres, signed: negative = erosion, kEcho only) of a depth-discontinuous
/// edge point at `range` metres: how far the extracted edge lies beyond the true one, perpendicular to
/// the ray, along `outward`. Without `surfaces` (or with unknown ones) kEcho is kThreshold.
double predictedInflation(double range, const Eigen::Vector3d& outward, const Eigen::Vector3d& ray,
                          const BeamModel& beam, const BeamCorrectionOptions& options,
                          const EdgeSurfaces& surfaces = {});

/// The bias vector E_i (metres, LiDAR frame) of Eq. (9): predictedInflation along the outward
/// direction made perpendicular to the ray, from the point's own surfaces. Zero for other edge types,
/// a zero outward vector, or when the correction is off.
Eigen::Vector3d inflationBias(const LidarEdgePoint& p, const BeamModel& beam, const BeamCorrectionOptions& options);

/// E_i for every point (same order).
std::vector<Eigen::Vector3d> inflationBiases(const LidarEdges& edges, const BeamModel& beam,
                                             const BeamCorrectionOptions& options);


}  // namespace mfcalib::calib
