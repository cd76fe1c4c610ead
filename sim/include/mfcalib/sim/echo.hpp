#pragma once
// The echo: the sub-rays' returns make a received waveform (each return is a copy of the emitted
// Gaussian pulse, delayed by its range and scaled by its energy); peaks of that waveform above the
// detection threshold are the echoes. Two surfaces closer than the pulse resolution c*tau/2 give
// one merged peak between them (bleeding); farther apart they give two echoes.
//
// Units: range in metres; energy in "reflectivity per square metre" (weight x reflectivity x
// cos(incidence) / range^2), so a pulse wholly on a Lambertian target of reflectivity rho at range
// r, normal incidence, has energy rho / r^2, and its echo's peak amplitude equals that energy.
#include <cstdint>
#include <string>
#include <vector>

#include "mfcalib/core/lidar_model.hpp"

namespace mfcalib::sim {

using mfcalib::ReturnMode;  // core/lidar_model.hpp, shared with the calibrator's beam model
using mfcalib::returnModeName;
using mfcalib::parseReturnMode;

struct EchoOptions {
  double pulse_width_ns = 4.0;            ///< FWHM of the emitted pulse (time)
  double detection_threshold = 2.77e-6;   ///< minimum peak amplitude (energy units above)
  double grid_step_sigmas = 0.125;        ///< waveform sampling step, in pulse range sigmas
  void check() const;
  /// 1-sigma of the pulse in range: (c * FWHM / 2) / 2.3548, metres.
  double rangeSigmaM() const;
};

/// One sub-ray's return.
struct SubRayReturn {
  double range = 0.0;
  double energy = 0.0;
  std::uint32_t object_id = 0;
  int sub_ray = 0;  ///< index within the pulse
  /// 1 / the sub-rays of the pulse's sampling this return stands for (local edge refinement: a
  /// first-pass sub-ray for its whole cell). The echo's object is the sub-ray contributing most
  /// per sub-ray, so one return standing for eight does not outweigh the eight it is compared with.
  float dominance = 1.0f;
  /// How far the ranges of the sub-rays it stands for reach from its own, metres (0: itself only):
  /// the labels match an echo to a surface within this much more (lidar_sim.hpp).
  float range_slack_m = 0.0f;
};

struct Echo {
  double range = 0.0;      ///< peak position, metres (noise-free)
  double amplitude = 0.0;  ///< peak height of the waveform (energy units)
  std::uint32_t object_id = 0;  ///< object of the sub-ray contributing most to the peak (per sub-ray)
  int dominant_sub_ray = -1;
};

/// Echoes of one pulse, sorted by range. `returns` may be reordered (sorted by range when they
/// span more than one cluster). `out` is cleared first; at most `max_echoes` are kept (the nearest).
void detectEchoes(std::vector<SubRayReturn>& returns, const EchoOptions& options, std::vector<Echo>* out,
                  int max_echoes = 8);

/// Indices into `echoes` (sorted by range) of the reported returns: strongest -> the highest
/// peak; first -> the nearest; dual -> the first and the strongest (one index when they coincide),
/// in range order.
void selectReturns(const std::vector<Echo>& echoes, ReturnMode mode, std::vector<int>* out);

/// Livox reflectivity byte from an echo: the reflectivity estimate rho = amplitude x range^2
/// (the normal-incidence, full-footprint Lambertian inverse; tilted or partly hit surfaces read
/// darker, as on the real sensor) maps 0..1 -> 0..150; above 1 (brighter than any diffuse surface:
/// retroreflectors) maps log-linearly 1..retro_max -> 151..255.
double livoxReflectivityByte(double amplitude, double range, double retro_max);

}  // namespace mfcalib::sim
