#pragma once
// The one LiDAR model table. The simulator uses a model's scan pattern and beam to make points
// (and inflation); the calibrator uses the same model's beam to undo the inflation. Keeping one
// definition makes the validation of the beam correction a check of physics, not of two copies.
//
// LiDAR frame: x forward (optical axis of a Livox), y left, z up.
#include <Eigen/Core>
#include <string>
#include <vector>

namespace mfcalib {

/// One wedge prism of a Risley scanner (HELIOS++ parameters for Livox sensors).
struct RisleyPrism {
  double wedge_deg = 0.0;          ///< wedge angle, degrees
  double refractive_index = 1.51;  ///< at 905 nm
  double rate_hz = 0.0;            ///< rotation rate, revolutions per second (sign = direction)
  double phase_deg = 0.0;          ///< rotation angle at t = 0, degrees
  /// Face order along the light path. true (the default, and what reproduces the datasheet fields
  /// of view with the HELIOS++ wedge angles): the inclined face meets the light first, the exit face
  /// is perpendicular to the optical axis. false: flat entrance face, inclined exit face.
  bool inclined_face_first = true;
};

/// The beam's footprint: an elliptical Gaussian. Divergences are full angles; `divergence_is_fwhm`
/// says whether they are full width at half maximum (sigma = FWHM / 2.3548) or 1/e^2 full widths
/// (sigma = full / 4). The "vertical" axis is the footprint axis that lies in the plane of the ray
/// and the LiDAR's z axis (the elevation direction); `orientation_deg` rotates it about the ray.
/// Which return of a pulse a LiDAR reports (a sensor setting; Livox: strongest by default). The
/// simulator forms returns this way and the calibrator's beam model predicts inflation for it.
enum class ReturnMode { kStrongest, kFirst, kDual };
std::string returnModeName(ReturnMode m);             ///< "strongest", "first", "dual"
ReturnMode parseReturnMode(const std::string& name);  ///< throws mfcalib::Error (usage) on unknown names

struct BeamModel {
  double divergence_vertical_deg = 0.0;    ///< full angle, degrees
  double divergence_horizontal_deg = 0.0;  ///< full angle, degrees
  double orientation_deg = 0.0;            ///< rotation of the vertical axis about the ray, degrees
  bool divergence_is_fwhm = true;
  /// Where the footprint ends: no energy beyond this Mahalanobis radius (in footprint sigmas; 3
  /// keeps 98.9% of a 2-D Gaussian). A real beam is clipped by its optics; the clip also bounds how far
  /// a bright surface can inflate (a Gaussian without end would let a retroreflector bloom without
  /// limit). The simulator samples exactly this truncated Gaussian and the calibrator's inflation model
  /// integrates it, so the two share one definition of the beam's tail.
  double tail_sigmas = 3.0;

  double sigmaVerticalRad() const;    ///< 1-sigma angular radius of the footprint, radians
  double sigmaHorizontalRad() const;
  /// Angular 1-sigma of the footprint along a unit direction `across` (in the footprint plane)
  /// given as the angle from the vertical axis, radians: sqrt((s_v cos a)^2 + (s_h sin a)^2).
  double sigmaAlongRad(double angle_from_vertical_rad) const;
};

struct LidarModel {
  enum class Kind { kRisley, kSpinning };

  std::string name;                   ///< lower case key: "avia", "mid40", "mid70", "horizon", "spin64", ...
  std::string description;
  Kind kind = Kind::kRisley;
  double points_per_second = 0.0;     ///< pulses per second, all beams together
  double fov_horizontal_deg = 0.0;    ///< datasheet field of view, full angle
  double fov_vertical_deg = 0.0;
  double range_sigma_m = 0.02;        ///< 1-sigma range noise
  double min_range_m = 1.0;           ///< blind zone
  double max_range_m = 200.0;
  double pulse_width_ns = 4.0;        ///< FWHM of the emitted pulse; sets the two-echo separation c*tau/2
  /// Detection limit: the datasheet range at which a 10% Lambertian target is still detected. The
  /// simulator's detection threshold is the echo energy of that target there, 0.1 / range^2.
  double detection_range_10pct_m = 100.0;
  BeamModel beam;

  // Risley scanners: prisms in the order the light crosses them, and the incident beams
  // (directions in the LiDAR frame before the first prism, one per laser channel).
  std::vector<RisleyPrism> prisms;
  std::vector<Eigen::Vector3d> incident_beams;

  // Spinning scanners: ring elevations (degrees, top to bottom) and rotation rate.
  std::vector<double> ring_elevations_deg;
  double rotation_hz = 10.0;

  /// Where the figures come from, and which of them are assumptions (for docs and `mfcalib info`).
  std::string sources;

  /// Pulse resolution in range, c * tau / 2 (metres): closer surfaces merge into one echo.
  double pulseResolutionM() const;
  /// Number of laser channels (incident beams or rings).
  int channels() const;
  /// Throws mfcalib::Error naming the model and the problem (empty prisms, non-positive rate, ...).
  void check() const;
};

/// The built-in table. Throws mfcalib::Error listing the known names for an unknown one.
const LidarModel& lidarModel(const std::string& name);
std::vector<std::string> lidarModelNames();

}  // namespace mfcalib
