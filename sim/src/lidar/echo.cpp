// Waveform echo detection (echo.hpp).
#include "mfcalib/sim/echo.hpp"

#include <algorithm>
#include <cmath>

#include "mfcalib/core/error.hpp"

namespace mfcalib::sim {
namespace {

constexpr double kSpeedOfLight = 299792458.0;
constexpr double kFwhmToSigma = 2.3548200450309493;

/// exp(-a) for a >= 0. Most sub-rays of a pulse return from one surface within a fraction of the
/// pulse width (a < 0.5), where the degree-10 Taylor polynomial is exact to 2e-11 relative and far
/// cheaper than libm; otherwise std::exp.
inline double expNeg(double a) {
  if (a >= 0.5) return std::exp(-a);
  double t = 1.0;
  for (int k = 10; k >= 1; --k) t = 1.0 - a * t / k;
  return t;
}

struct Waveform {
  const SubRayReturn* r;
  int n;
  double inv_two_s2;
  double inv_s2;
  double value(double x) const {
    double w = 0.0;
    for (int k = 0; k < n; ++k) {
      const double u = x - r[k].range;
      w += r[k].energy * expNeg(u * u * inv_two_s2);
    }
    return w;
  }
  /// First and second derivative, for Newton refinement of a peak.
  void derivatives(double x, double* d1, double* d2) const {
    *d1 = 0.0;
    *d2 = 0.0;
    for (int k = 0; k < n; ++k) {
      const double u = r[k].range - x;
      const double g = r[k].energy * expNeg(u * u * inv_two_s2);
      *d1 += g * u * inv_s2;
      *d2 += g * (u * u * inv_s2 - 1.0) * inv_s2;
    }
  }
};

/// Echoes of one cluster of returns [begin, end) whose neighbours are far apart (> 6 sigma).
void clusterEchoes(const SubRayReturn* r, int n, double sigma, const EchoOptions& o, std::vector<Echo>* out) {
  const Waveform wf{r, n, 0.5 / (sigma * sigma), 1.0 / (sigma * sigma)};
  const double lo = r[0].range, hi = r[n - 1].range;
  if (hi - lo < 0.05 * sigma) {
    // Nearly coincident returns: the peak is at the energy-weighted mean to O(span^2 / sigma).
    double e = 0.0, er = 0.0;
    for (int k = 0; k < n; ++k) {
      e += r[k].energy;
      er += r[k].energy * r[k].range;
    }
    if (e > 0.0) out->push_back({er / e, wf.value(er / e), 0, -1});
    return;
  }
  if (hi - lo < sigma) {
    // Equal-width Gaussians whose centres lie within one sigma sum to a unimodal waveform (two
    // of them stay unimodal up to 2 sigma apart): Newton from the energy-weighted mean finds its peak.
    double e = 0.0, er = 0.0;
    for (int k = 0; k < n; ++k) {
      e += r[k].energy;
      er += r[k].energy * r[k].range;
    }
    double p = er / e;
    for (int it = 0; it < 8; ++it) {
      double d1, d2;
      wf.derivatives(p, &d1, &d2);
      if (!(d2 < 0.0)) break;
      const double np = std::clamp(p - d1 / d2, lo, hi);
      const bool done = std::abs(np - p) < 1e-7;
      p = np;
      if (done) break;
    }
    out->push_back({p, wf.value(p), 0, -1});
    return;
  }
  // Sample the waveform between the extreme returns (every peak lies there), find local maxima,
  // refine each with Newton steps on the analytic sum of Gaussians.
  const double h = o.grid_step_sigmas * sigma;
  const int m = static_cast<int>(std::ceil((hi - lo) / h)) + 1;
  const double step = (hi - lo) / (m - 1);
  double prev = wf.value(lo - step), cur = wf.value(lo);
  for (int i = 0; i < m; ++i) {
    const double x = lo + i * step;
    const double next = wf.value(x + step);
    if (cur >= prev && cur > next) {
      double p = x;
      for (int it = 0; it < 4; ++it) {
        double d1, d2;
        wf.derivatives(p, &d1, &d2);
        if (!(d2 < 0.0)) break;
        const double np = std::clamp(p - d1 / d2, x - step, x + step);
        if (std::abs(np - p) < 1e-7) {
          p = np;
          break;
        }
        p = np;
      }
      out->push_back({p, wf.value(p), 0, -1});
    }
    prev = cur;
    cur = next;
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
  const auto by_range = [](const SubRayReturn& a, const SubRayReturn& b) { return a.range < b.range; };
  if (!std::is_sorted(returns.begin(), returns.end(), by_range)) std::sort(returns.begin(), returns.end(), by_range);
  const double sigma = options.rangeSigmaM();
  const int n = static_cast<int>(returns.size());
  int begin = 0;
  for (int k = 1; k <= n; ++k) {
    if (k == n || returns[k].range - returns[k - 1].range > 6.0 * sigma) {
      clusterEchoes(returns.data() + begin, k - begin, sigma, options, out);
      begin = k;
    }
  }
  // Threshold, then attribute each echo to the sub-ray contributing most at its peak.
  const double inv_two_s2 = 0.5 / (sigma * sigma);
  std::size_t kept = 0;
  for (std::size_t e = 0; e < out->size(); ++e) {
    Echo echo = (*out)[e];
    if (!(echo.amplitude >= options.detection_threshold)) continue;
    double best = -1.0;
    for (const SubRayReturn& r : returns) {
      const double u = r.range - echo.range;
      if (std::abs(u) > 6.0 * sigma) continue;
      const double c = r.energy * expNeg(u * u * inv_two_s2);
      if (c > best) {
        best = c;
        echo.object_id = r.object_id;
        echo.dominant_sub_ray = r.sub_ray;
      }
    }
    (*out)[kept++] = echo;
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
