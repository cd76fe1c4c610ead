// Waveform echo detection (echo.hpp).
//
// Speed: a pulse's echoes are computed from its 32-256 returns, millions of times per capture, so
// every exponential counts. Three things keep it cheap without changing what is computed:
//   - the returns are sorted only when they may form several clusters (a span over 6 sigma);
//   - exp(-a) is a polynomial whose degree follows the largest argument of the cluster: a cluster
//     within a twentieth of the pulse sigma needs 5 terms, a unimodal one (span < sigma) 14;
//   - the waveform samples of a wide cluster come from the Gaussian's recurrence along the grid
//     (g(x + h) = g(x) q, q(x + h) = q(x) exp(-h^2 / sigma^2)), 3 products per sample and return
//     instead of an exponential, from each return's nearest sample outwards.
// Each is exact to a few units in the last place of the sums (tests/sim/test_echo_accuracy.cpp
// holds them against the plain std::exp evaluation of the same definition).
#include "mfcalib/sim/echo.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>

#include "mfcalib/core/error.hpp"

namespace mfcalib::sim {
namespace {

constexpr double kSpeedOfLight = 299792458.0;
constexpr double kFwhmToSigma = 2.3548200450309493;
constexpr double kLog2e = 1.4426950408889634;
constexpr double kLn2Hi = 0.6931471803691238;      // ln 2 split in two parts, so that a - k ln 2
constexpr double kLn2Lo = 1.9082149292705877e-10;  // is exact for the k that occur here
constexpr int kMaxDegree = 20;

/// (-1)^j / j!, the Taylor coefficients of exp(-a).
struct Coefficients {
  double c[kMaxDegree + 1];
  constexpr Coefficients() : c() {
    double f = 1.0;
    for (int j = 0; j <= kMaxDegree; ++j) {
      if (j > 0) f /= j;
      c[j] = (j % 2 == 0) ? f : -f;
    }
  }
};
constexpr Coefficients kTaylor;

/// The lowest degree d whose Taylor polynomial of exp(-a) is exact to 1e-17 relative for |a| <=
/// a_max (the remainder a^(d+1) / (d+1)! over exp(-a_max)); kMaxDegree (exact to 1e-17 up to
/// a_max = 1.1) at most.
int degreeFor(double a_max) {
  if (!(a_max > 0.0)) return 0;
  double term = a_max;  // a^(d+1) / (d+1)! for d = 0
  for (int d = 0; d < kMaxDegree; ++d) {
    if (term <= 1e-17 * std::exp(-a_max)) return d;
    term *= a_max / (d + 2);
  }
  return kMaxDegree;
}

/// exp(-a) for 0 <= a <= a_max with the degree from degreeFor(a_max) (Horner).
inline double expNegPoly(double a, int degree) {
  double p = kTaylor.c[degree];
  for (int j = degree - 1; j >= 0; --j) p = p * a + kTaylor.c[j];
  return p;
}

/// exp(-a) for a >= 0 (and rounding errors below it): a = k ln 2 + r with |r| <= ln 2 / 2, exp(-r) by its degree-13 Taylor
/// polynomial (remainder 4e-18), then 2^-k put into the exponent. 0 beyond a = 700 (exp(-700) is
/// 1e-304: no echo hangs on it), NaN gives 0 too.
inline double expNeg(double a) {
  if (!(a < 700.0)) return 0.0;
  const int k = static_cast<int>(a * kLog2e + 0.5);
  const double r = (a - k * kLn2Hi) - k * kLn2Lo;
  double p = kTaylor.c[13];
  for (int j = 12; j >= 0; --j) p = p * r + kTaylor.c[j];
  const std::uint64_t bits = static_cast<std::uint64_t>(1023 - k) << 52;
  double scale;
  std::memcpy(&scale, &bits, sizeof scale);
  return p * scale;
}

/// Samples of the waveform at lo + i step, i in [-1, m] (index i + 1 in w), by the recurrence of
/// each return's Gaussian from its nearest sample outwards, over the samples within 8.5 sigma of it
/// (beyond, a return adds less than 3e-16 of its peak). Every return lies in [lo, lo + (m - 1)
/// step], so the recurrence's factors are exp of arguments >= 0. Four returns at a time: their
/// recurrences are independent chains of products, which the processor overlaps.
void sampleWaveform(const SubRayReturn* r, int n, double lo, double step, int m, double sigma,
                    std::vector<double>* w) {
  w->assign(static_cast<std::size_t>(m) + 2, 0.0);
  double* out = w->data() + 1;  // out[i] for i in [-1, m]
  const double inv_two_s2 = 0.5 / (sigma * sigma);
  const double c = expNeg(2.0 * step * step * inv_two_s2);  // exp(-h^2 / sigma^2)
  const int reach = static_cast<int>(std::ceil(8.5 * sigma / step));
  constexpr int kLanes = 4;
  for (int k0 = 0; k0 < n; k0 += kLanes) {
    const int lanes = std::min(kLanes, n - k0);
    int i0[kLanes], right[kLanes], left[kLanes];
    double g0[kLanes], qr[kLanes], ql[kLanes];
    int steps = 0;
    for (int l = 0; l < lanes; ++l) {
      const SubRayReturn& ret = r[k0 + l];
      i0[l] = std::clamp(static_cast<int>(std::lround((ret.range - lo) / step)), -1, m);
      const double u0 = (lo + i0[l] * step) - ret.range;  // sample minus return
      g0[l] = ret.energy * expNeg(u0 * u0 * inv_two_s2);
      // g(i + 1) = g(i) exp(-((u + h)^2 - u^2) / 2 s^2) = g(i) q(i), q(i + 1) = q(i) c; to the left
      // the same with -h.
      qr[l] = expNeg((2.0 * u0 * step + step * step) * inv_two_s2);
      ql[l] = expNeg((-2.0 * u0 * step + step * step) * inv_two_s2);
      right[l] = std::min(m, i0[l] + reach) - i0[l];
      left[l] = i0[l] - std::max(-1, i0[l] - reach);
      steps = std::max({steps, right[l], left[l]});
      out[i0[l]] += g0[l];
    }
    double gr[kLanes], gl[kLanes];
    for (int l = 0; l < lanes; ++l) gr[l] = gl[l] = g0[l];
    for (int j = 1; j <= steps; ++j) {
      for (int l = 0; l < lanes; ++l) {
        gr[l] *= qr[l];
        qr[l] *= c;
        gl[l] *= ql[l];
        ql[l] *= c;
        if (j <= right[l]) out[i0[l] + j] += gr[l];
        if (j <= left[l]) out[i0[l] - j] += gl[l];
      }
    }
  }
}

/// The waveform's peak in [lo, hi] around `anchor` (or its value at the anchor when `at_anchor`),
/// from the returns within 8 sigma of the anchor (the others add less than 1e-14 of their energy).
/// With u_k = r_k - anchor and G_k = e_k exp(-u_k^2 / 2 s^2), the waveform at anchor + d is
/// exp(-d^2 / 2 s^2) A(d / s^2), A(t) = sum_k G_k exp(u_k t) = sum_j M_j t^j / j!, M_j = sum_k
/// G_k u_k^j: its peak is the root of B(t) - s^2 t A(t) (B: the series of M_{j+1}), found by Newton
/// on the series, O(j) a step instead of O(n). |u_k t| <= max |u_k| max |t| bounds the series'
/// remainder and sets its length (at most 1.1: a unimodal cluster's span^2 / s^2 < 1; 8 s x one
/// grid step of s / 8 = 1).
Echo peakNear(const SubRayReturn* r, int n, double anchor, double lo, double hi, double sigma, bool at_anchor,
              std::vector<double>* scratch) {
  const double s2 = sigma * sigma, inv_two_s2 = 0.5 / s2, reach = 8.0 * sigma;
  scratch->resize(static_cast<std::size_t>(3 * n));
  double* u = scratch->data();
  double* G = u + n;
  int* index = reinterpret_cast<int*>(G + n);
  int m = 0;
  double u_max = 0.0;
  for (int k = 0; k < n; ++k) {
    const double d = r[k].range - anchor;
    if (!(std::abs(d) <= reach)) continue;
    u[m] = d;
    index[m++] = k;
    u_max = std::max(u_max, std::abs(d));
  }
  const double a_max = u_max * u_max * inv_two_s2;
  const int degree = a_max <= 1.1 ? degreeFor(a_max) : -1;
  for (int j = 0; j < m; ++j) {
    const double a = u[j] * u[j] * inv_two_s2;
    G[j] = r[index[j]].energy * (degree >= 0 ? expNegPoly(a, degree) : expNeg(a));
  }
  double t = 0.0;
  const double t_lo = (lo - anchor) / s2, t_hi = (hi - anchor) / s2;
  const double x = u_max * std::max(std::abs(t_lo), std::abs(t_hi));  // bound on |u_k t|
  const int terms = std::max(2, degreeFor(x));
  if (!at_anchor && m > 0) {
    double M[kMaxDegree + 3] = {};
    for (int j = 0; j < m; ++j) {
      double p = G[j];
      for (int q = 0; q <= terms + 1; ++q) {
        M[q] += p;
        p *= u[j];
      }
    }
    // A, B and their derivatives at t as truncated series (the factorials by recurrence).
    auto series = [&](int first, int count) {
      double sum = 0.0, f = 1.0;
      for (int q = 0; q < count; ++q) {
        sum += M[first + q] * f;
        f *= t / (q + 1);
      }
      return sum;
    };
    for (int it = 0; it < 20; ++it) {
      const double A = series(0, terms + 1), B = series(1, terms + 1);
      const double dA = series(1, terms), dB = series(2, terms);
      const double F = B - s2 * t * A, dF = dB - s2 * A - s2 * t * dA;
      if (!(dF < 0.0)) break;
      const double nt = std::clamp(t - F / dF, t_lo, t_hi);
      const bool done = std::abs(nt - t) * s2 < 1e-12;
      t = nt;
      if (done) break;
    }
  }
  // The amplitude and the dominant return, from G_k exp(u_k t).
  double w = 0.0, best = -1.0;
  int dominant = 0;
  const int edegree = std::min(kMaxDegree, degreeFor(x));
  for (int j = 0; j < m; ++j) {
    const double c = t == 0.0 ? G[j] : G[j] * expNegPoly(-u[j] * t, edegree);
    w += c;
    if (c > best) {
      best = c;
      dominant = index[j];
    }
  }
  const double d = s2 * t;
  return {anchor + d, w * expNeg(d * d * inv_two_s2), r[dominant].object_id, r[dominant].sub_ray};
}

/// The peak of a cluster whose returns span at most 2 sigma, from its energy-weighted mean. Its
/// waveform f is log-concave there: with p_k(x) the shares of the returns in f(x), (log f)'' =
/// (Var_p(r) - s^2) / s^4, and a distribution on an interval of length 2 s has a variance of at
/// most s^2. So f has one peak, which Newton's method on log f finds: x += s^2 (E_p r - x) /
/// (s^2 - Var_p r), from the shares at x (n exponentials a step).
Echo logConcavePeak(const SubRayReturn* r, int n, double mean, double lo, double hi, double sigma) {
  const double s2 = sigma * sigma, inv_two_s2 = 0.5 / s2;
  double x = mean;
  for (int it = 0; it < 30; ++it) {
    double S0 = 0.0, S1 = 0.0, S2 = 0.0;
    for (int k = 0; k < n; ++k) {
      const double u = r[k].range - x;
      const double p = r[k].energy * expNeg(u * u * inv_two_s2);
      S0 += p;
      S1 += p * u;
      S2 += p * u * u;
    }
    if (!(S0 > 0.0)) break;
    const double shift = S1 / S0, var = S2 / S0 - shift * shift;
    if (!(var < s2)) break;
    const double nx = std::clamp(x + s2 * shift / (s2 - var), lo, hi);
    const bool done = std::abs(nx - x) < 1e-12;
    x = nx;
    if (done) break;
  }
  double w = 0.0, best = -1.0;
  int dominant = 0;
  for (int k = 0; k < n; ++k) {
    const double u = r[k].range - x;
    const double c = r[k].energy * expNeg(u * u * inv_two_s2);
    w += c;
    if (c > best) {
      best = c;
      dominant = k;
    }
  }
  return {x, w, r[dominant].object_id, r[dominant].sub_ray};
}

/// Echoes of one cluster of returns whose neighbours are far apart (> 6 sigma); lo, hi its
/// extreme ranges.
void clusterEchoes(const SubRayReturn* r, int n, double lo, double hi, double sigma, const EchoOptions& o,
                   std::vector<double>* grid, std::vector<double>* moments, std::vector<Echo>* out) {
  const double span = hi - lo;
  if (span < sigma) {
    // Nearly coincident returns (span < 0.05 sigma): the peak is taken at the energy-weighted mean
    // (to O(span^2 / sigma)). Up to a sigma apart, equal-width Gaussians sum to a unimodal waveform
    // (two of them stay unimodal up to 2 sigma apart) whose peak is found by Newton from that mean.
    double e = 0.0, er = 0.0;
    for (int k = 0; k < n; ++k) {
      e += r[k].energy;
      er += r[k].energy * r[k].range;
    }
    if (!(e > 0.0)) return;
    out->push_back(peakNear(r, n, er / e, lo, hi, sigma, span < 0.05 * sigma, moments));
    return;
  }
  if (span <= 2.0 * sigma) {
    // One peak (logConcavePeak): the one local maximum the samples below would find.
    double e = 0.0, er = 0.0;
    for (int k = 0; k < n; ++k) {
      e += r[k].energy;
      er += r[k].energy * r[k].range;
    }
    if (!(e > 0.0)) return;
    out->push_back(logConcavePeak(r, n, er / e, lo, hi, sigma));
    return;
  }
  // Sample the waveform between the extreme returns (every peak lies there), find local maxima,
  // refine each with Newton steps on the analytic sum of Gaussians. The steps stay within one
  // sample of the maximum, where every return is at most span + step away.
  const double h = o.grid_step_sigmas * sigma;
  const int m = static_cast<int>(std::ceil(span / h)) + 1;
  const double step = span / (m - 1);
  sampleWaveform(r, n, lo, step, m, sigma, grid);
  const double* w = grid->data() + 1;
  for (int i = 0; i < m; ++i) {
    const double prev = w[i - 1], cur = w[i], next = w[i + 1];
    if (!(cur >= prev && cur > next)) continue;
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
