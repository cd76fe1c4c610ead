#pragma once
// The footprint's energy beyond a straight edge, for a Gaussian footprint clipped at a radius.
//
// The LiDAR beam is an elliptical Gaussian that carries no energy beyond the Mahalanobis radius R
// (BeamModel::tail_sigmas). Scaled to its own sigmas the ellipse is a unit-variance disc of radius R,
// and an edge stays a straight line, so the fraction of the energy beyond the line at x sigmas (sigma
// measured across the edge, calib::beamSigmaAcross) is the same for every orientation:
//
//   P_R(x) = (1 / F(R)) int_x^R phi(s) erf(sqrt((R^2 - s^2) / 2)) ds,   F(R) = 1 - exp(-R^2 / 2),
//
// phi the standard normal density: the strip at s holds phi(s) times the part of the disc's chord
// there. Without the clip (R -> inf) this is erfc(x / sqrt2) / 2, sensor-facts.md's f(x); with it, P
// reaches 0 at x = R, so no surface, however bright, is reported farther out than R sigmas.
namespace mfcalib::calib {

/// P_R(x): energy fraction beyond x footprint sigmas (x in any real; 1 below -R, 0 above R).
/// R in [1, 6] (outside: mfcalib::Error).
double footprintTailFraction(double x, double tail_sigmas);

/// The x at which P_R(x) = f, for f in (0, 1) (outside: mfcalib::Error): how far beyond an edge the
/// footprint's centre lies when a fraction f of its energy is still on the near side.
double footprintTailInverse(double f, double tail_sigmas);

}  // namespace mfcalib::calib
