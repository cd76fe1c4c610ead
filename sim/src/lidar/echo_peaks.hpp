#pragma once
// Private: the peaks of a pulse's received waveform, the sum of its returns' Gaussians of range
// sigma (echo.hpp); echo.cpp cuts the returns into clusters and picks, per cluster, which of these
// finds its peaks (echo_peaks.cpp: the definitions and why each is exact).
#include <vector>

#include "mfcalib/sim/echo.hpp"

namespace mfcalib::sim::detail {

/// The waveform of the n returns sampled at lo + i step for i in [-1, m]: the returned pointer,
/// indexed by i, points into `w`. Every return lies in [lo, lo + (m - 1) step].
const double* sampleWaveform(const SubRayReturn* r, int n, double lo, double step, int m, double sigma,
                             std::vector<double>* w);

/// The waveform's peak in [lo, hi] near `anchor` (its value at the anchor when `at_anchor`), by
/// Newton on the series of the returns' moments about the anchor; `scratch` is reused.
Echo peakNear(const SubRayReturn* r, int n, double anchor, double lo, double hi, double sigma, bool at_anchor,
              std::vector<double>* scratch);

/// The one peak of a cluster spanning at most 2 sigma (its waveform is log-concave there), by
/// Newton on the log of the waveform from `mean` (the energy-weighted mean range).
Echo logConcavePeak(const SubRayReturn* r, int n, double mean, double lo, double hi, double sigma);

}  // namespace mfcalib::sim::detail
