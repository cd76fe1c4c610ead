// Waveform echo detection (echo.hpp): the returns cut into clusters, each cluster's peaks
// (echo_peaks.hpp), the threshold and the reported returns.
//
// Speed: the returns are sorted only when they may form several clusters (a span over 6 sigma);
// what keeps each cluster's peak search cheap is in echo_peaks.cpp.
#include "mfcalib/sim/echo.hpp"

#include <algorithm>
#include <cmath>

#include "lidar/echo_peaks.hpp"
#include "mfcalib/core/error.hpp"

namespace mfcalib::sim {
namespace {

using detail::logConcavePeak;
using detail::peakNear;
using detail::sampleWaveform;

constexpr double kSpeedOfLight = 299792458.0;
constexpr double kFwhmToSigma = 2.3548200450309493;

/// Echoes of one cluster of returns whose neighbours are far apart (> 6 sigma); lo, hi its
/// extreme ranges.
void clusterEchoes(const SubRayReturn* r, int n, double lo, double hi, double sigma, const EchoOptions& o,
                   std::vector<double>* grid, std::vector<double>* moments, std::vector<Echo>* out) {
  const double span = hi - lo;
  // The waveform never exceeds the cluster's energy (each return's Gaussian peaks at its energy):
  // a cluster below the threshold has no echo, and its peaks need not be found.
  // With the energy-weighted range sum beside it (the narrow clusters' start): two independent
  // chains of additions in one pass.
  double energy = 0.0, er = 0.0;
  for (int k = 0; k < n; ++k) {
    energy += r[k].energy;
    er += r[k].energy * r[k].range;
  }
  const double threshold = o.detection_threshold * (1.0 - 1e-9);
  if (energy < threshold) return;
  if (span < sigma) {
    // Nearly coincident returns (span < 0.05 sigma): the peak is taken at the energy-weighted mean
    // (to O(span^2 / sigma)). Up to a sigma apart, equal-width Gaussians sum to a unimodal waveform
    // (two of them stay unimodal up to 2 sigma apart) whose peak is found by Newton from that mean.
    out->push_back(peakNear(r, n, er / energy, lo, hi, sigma, span < 0.05 * sigma, moments));
    return;
  }
  if (span <= 2.0 * sigma) {
    // One peak (logConcavePeak): the one local maximum the samples below would find.
    out->push_back(logConcavePeak(r, n, er / energy, lo, hi, sigma));
    return;
  }
  // Sample the waveform between the extreme returns (every peak lies there), find local maxima,
  // refine each with Newton steps on the analytic sum of Gaussians. The steps stay within one
  // sample of the maximum, where every return is at most span + step away.
  const double h = o.grid_step_sigmas * sigma;
  const int m = static_cast<int>(std::ceil(span / h)) + 1;
  const double step = span / (m - 1);
  const double* w = sampleWaveform(r, n, lo, step, m, sigma, grid);
  // A sample's local maximum lies within energy step^2 / (2 sigma^2) of the waveform's peak near it
  // (|f''| <= energy / sigma^2 for a sum of Gaussians): one further below the threshold would give
  // an echo dropped below, so it is not refined (most are the ripples of a wide, weak waveform).
  const double skip_below = threshold - 0.5 * energy * (step / sigma) * (step / sigma);
  for (int i = 0; i < m; ++i) {
    const double prev = w[i - 1], cur = w[i], next = w[i + 1];
    if (!(cur >= prev && cur > next) || cur < skip_below) continue;
    const double x = lo + i * step;
    out->push_back(peakNear(r, n, x, x - step, x + step, sigma, false, moments));
  }
}

}  // namespace

void EchoOptions::check() const {
  if (!(pulse_width_ns > 0.0)) throw Error("echo: pulse_width_ns must be positive");
  if (!(detection_threshold > 0.0)) throw Error("echo: detection_threshold must be positive");
  if (!(grid_step_sigmas > 0.0 && grid_step_sigmas <= 0.5)) throw Error("echo: grid_step_sigmas must be in (0, 0.5]");
}

double EchoOptions::rangeSigmaM() const { return kSpeedOfLight * pulse_width_ns * 1e-9 / 2.0 / kFwhmToSigma; }

void detectEchoes(std::vector<SubRayReturn>& returns, const EchoOptions& options, std::vector<Echo>* out,
                  int max_echoes) {
  out->clear();
  if (returns.empty()) return;
  const double sigma = options.rangeSigmaM();
  const int n = static_cast<int>(returns.size());
  thread_local std::vector<double> grid, moments;
  double lo = returns[0].range, hi = lo;
  for (const SubRayReturn& r : returns) {
    lo = std::min(lo, r.range);
    hi = std::max(hi, r.range);
  }
  if (hi - lo <= 6.0 * sigma) {
    clusterEchoes(returns.data(), n, lo, hi, sigma, options, &grid, &moments, out);
  } else {
    const auto by_range = [](const SubRayReturn& a, const SubRayReturn& b) { return a.range < b.range; };
    std::sort(returns.begin(), returns.end(), by_range);
    int begin = 0;
    for (int k = 1; k <= n; ++k) {
      if (k == n || returns[k].range - returns[k - 1].range > 6.0 * sigma) {
        clusterEchoes(returns.data() + begin, k - begin, returns[begin].range, returns[k - 1].range, sigma, options,
                      &grid, &moments, out);
        begin = k;
      }
    }
  }
  // Threshold; each echo is attributed to the return contributing most at its peak (within its
  // cluster: the others are more than 6 sigma away, below 1e-8 of any return's peak).
  std::size_t kept = 0;
  for (std::size_t e = 0; e < out->size(); ++e) {
    if (!((*out)[e].amplitude >= options.detection_threshold)) continue;
    (*out)[kept++] = (*out)[e];
    if (static_cast<int>(kept) == max_echoes) break;
  }
  out->resize(kept);
}

void selectReturns(const std::vector<Echo>& echoes, ReturnMode mode, std::vector<int>* out) {
  out->clear();
  if (echoes.empty()) return;
  int strongest = 0;
  for (int i = 1; i < static_cast<int>(echoes.size()); ++i)
    if (echoes[i].amplitude > echoes[strongest].amplitude) strongest = i;
  switch (mode) {
    case ReturnMode::kStrongest: out->push_back(strongest); break;
    case ReturnMode::kFirst: out->push_back(0); break;
    case ReturnMode::kDual:
      out->push_back(0);
      if (strongest != 0) out->push_back(strongest);
      break;
  }
}

double livoxReflectivityByte(double amplitude, double range, double retro_max) {
  const double rho = amplitude * range * range;
  if (!(rho > 0.0)) return 0.0;
  if (rho <= 1.0) return std::round(150.0 * rho);
  const double t = retro_max > 1.0 ? std::log(rho) / std::log(retro_max) : 1.0;
  return std::round(151.0 + 104.0 * std::clamp(t, 0.0, 1.0));
}

}  // namespace mfcalib::sim
