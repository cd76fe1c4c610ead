// The waveform's peaks (echo_peaks.hpp).
//
// Speed: a pulse's echoes are computed from its 32-256 returns, millions of times per capture, so
// every exponential counts. Two things keep it cheap without changing what is computed:
//   - exp(-a) is a polynomial whose degree follows the largest argument of the cluster: a cluster
//     within a twentieth of the pulse sigma needs 5 terms, a unimodal one (span < sigma) 14;
//   - the waveform samples of a wide cluster come from the Gaussian's recurrence along the grid
//     (g(x + h) = g(x) q, q(x + h) = q(x) exp(-h^2 / sigma^2)), 3 products per sample and return
//     instead of an exponential, from each return's nearest sample outwards.
// Each is exact to a few units in the last place of the sums (tests/sim/test_echo_accuracy.cpp
// holds them against the plain std::exp evaluation of the same definition).
#include "lidar/echo_peaks.hpp"

#include <algorithm>
#include <cmath>

#include "lidar/echo_math.hpp"

namespace mfcalib::sim::detail {
namespace {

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

/// One side's recurrence of four lanes (g <- g q, q <- q c), two lanes a product.
struct SideChain {
  Pair g01, g23, q01, q23;
  /// The next sample's four terms into g[0..3].
  void step(Pair cc, double* g) {
    g01 = mulPair(g01, q01);
    g23 = mulPair(g23, q23);
    q01 = mulPair(q01, cc);
    q23 = mulPair(q23, cc);
    storePair(g, g01);
    storePair(g + 2, g23);
  }
};

}  // namespace

/// Samples of the waveform at lo + i step, i in [-1, m] (the returned pointer's index i), by the
/// recurrence of each return's Gaussian from its nearest sample outwards, over the samples within
/// 8.5 sigma of it (beyond, a return adds less than 3e-16 of its peak). Every return lies in [lo,
/// lo + (m - 1) step], so the recurrence's factors are exp of arguments >= 0. Four returns at a
/// time: their recurrences are independent chains of products, which the processor overlaps (two
/// lanes a product). w has a margin of `reach` samples on each side, so that the four lanes run as
/// far as the longest of them without a test per sample: what a lane adds beyond [-1, m] falls in
/// the margin, and every sample inside receives the same terms in the same order. The right-hand
/// chains stop where the farthest of them leaves [-1, m], the left-hand ones likewise: beyond,
/// every one of their terms would fall in the margin.
const double* sampleWaveform(const SubRayReturn* r, int n, double lo, double step, int m, double sigma,
                             std::vector<double>* w) {
  const double inv_two_s2 = 0.5 / (sigma * sigma);
  const double c = expNeg(2.0 * step * step * inv_two_s2);  // exp(-h^2 / sigma^2)
  const int reach = static_cast<int>(std::ceil(8.5 * sigma / step));
  w->assign(static_cast<std::size_t>(m) + 2 + 2 * static_cast<std::size_t>(reach), 0.0);
  double* out = w->data() + 1 + reach;  // out[i] for i in [-1 - reach, m + reach]
  constexpr int kLanes = 4;
  const Pair cc = makePair(c, c);
  for (int k0 = 0; k0 < n; k0 += kLanes) {
    const int lanes = std::min(kLanes, n - k0);
    int i0[kLanes] = {};
    double g0[kLanes] = {}, qr[kLanes] = {}, ql[kLanes] = {};
    int steps_r = 0, steps_l = 0;
    // The exponents of each lane's Gaussian at its nearest sample and of its first ratios (unused
    // lanes: 0), then their exponentials two at a time.
    double ag[kLanes] = {}, ar[kLanes] = {}, al[kLanes] = {};
    for (int l = 0; l < lanes; ++l) {
      const SubRayReturn& ret = r[k0 + l];
      i0[l] = std::clamp(static_cast<int>(std::lround((ret.range - lo) / step)), -1, m);
      const double u0 = (lo + i0[l] * step) - ret.range;  // sample minus return
      ag[l] = u0 * u0 * inv_two_s2;
      // g(i + 1) = g(i) exp(-((u + h)^2 - u^2) / 2 s^2) = g(i) q(i), q(i + 1) = q(i) c; to the left
      // the same with -h.
      ar[l] = (2.0 * u0 * step + step * step) * inv_two_s2;
      al[l] = (-2.0 * u0 * step + step * step) * inv_two_s2;
      const int right = std::min(m, i0[l] + reach) - i0[l];
      const int left = i0[l] - std::max(-1, i0[l] - reach);
      steps_r = std::max(steps_r, right);
      steps_l = std::max(steps_l, left);
    }
    for (int l = 0; l < kLanes; l += 2) {
      storePair(g0 + l, expNeg2(loadPair(ag + l)));
      storePair(qr + l, expNeg2(loadPair(ar + l)));
      storePair(ql + l, expNeg2(loadPair(al + l)));
    }
    for (int l = 0; l < kLanes; ++l) {
      g0[l] = l < lanes ? r[k0 + l].energy * g0[l] : 0.0;
      if (l < lanes) out[i0[l]] += g0[l];
    }
    // Unused lanes start at 0: their products stay 0 and are never added.
    SideChain right{loadPair(g0), loadPair(g0 + 2), loadPair(qr), loadPair(qr + 2)};
    SideChain left{right.g01, right.g23, loadPair(ql), loadPair(ql + 2)};
    double gr[kLanes], gl[kLanes];
    const int both = std::min(steps_r, steps_l);
    int j = 1;
    for (; j <= both; ++j) {
      right.step(cc, gr);
      left.step(cc, gl);
      if (lanes == kLanes) {
        // The common case, unrolled: the same additions in the same order.
        out[i0[0] + j] += gr[0];
        out[i0[0] - j] += gl[0];
        out[i0[1] + j] += gr[1];
        out[i0[1] - j] += gl[1];
        out[i0[2] + j] += gr[2];
        out[i0[2] - j] += gl[2];
        out[i0[3] + j] += gr[3];
        out[i0[3] - j] += gl[3];
        continue;
      }
      for (int l = 0; l < lanes; ++l) {
        out[i0[l] + j] += gr[l];
        out[i0[l] - j] += gl[l];
      }
    }
    // One side only (the other's terms would all fall in the margin from here on).
    for (; j <= steps_r; ++j) {
      right.step(cc, gr);
      for (int l = 0; l < lanes; ++l) out[i0[l] + j] += gr[l];
    }
    for (; j <= steps_l; ++j) {
      left.step(cc, gl);
      for (int l = 0; l < lanes; ++l) out[i0[l] - j] += gl[l];
    }
  }
  return out;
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
  const Pair inv2 = makePair(inv_two_s2, inv_two_s2);
  int j2 = 0;
  if (degree >= 0) {
    // Eight returns a step: four Horner chains in flight (expNegPolyN).
    for (; j2 + 7 < m; j2 += 8) {
      Pair a[4], g[4];
      for (int l = 0; l < 4; ++l) {
        const Pair ul = loadPair(u + j2 + 2 * l);
        a[l] = mulPair(mulPair(ul, ul), inv2);
      }
      expNegPolyN(a, degree, g);
      for (int l = 0; l < 4; ++l) {
        const int k = j2 + 2 * l;
        storePair(G + k, mulPair(makePair(r[index[k]].energy, r[index[k + 1]].energy), g[l]));
      }
    }
  }
  for (; j2 + 1 < m; j2 += 2) {
    const Pair uj = loadPair(u + j2);
    const Pair a = mulPair(mulPair(uj, uj), inv2);
    const Pair g = degree >= 0 ? expNegPoly2(a, degree) : expNeg2(a);
    storePair(G + j2, mulPair(makePair(r[index[j2]].energy, r[index[j2 + 1]].energy), g));
  }
  for (; j2 < m; ++j2) {
    const double a = u[j2] * u[j2] * inv_two_s2;
    G[j2] = r[index[j2]].energy * (degree >= 0 ? expNegPoly(a, degree) : expNeg(a));
  }
  double t = 0.0;
  const double t_lo = (lo - anchor) / s2, t_hi = (hi - anchor) / s2;
  const double x = u_max * std::max(std::abs(t_lo), std::abs(t_hi));  // bound on |u_k t|
  const int x_degree = degreeFor(x);
  const int terms = std::max(2, x_degree);
  if (!at_anchor && m > 0) {
    // M_q = sum_j G_j u_j^q, summed in j's order; the powers of eight returns at a time (four
    // chains of products in flight, each M_q loaded and stored once per eight returns), then two,
    // then one.
    double M[kMaxDegree + 3] = {};
    int j = 0;
    for (; j + 7 < m; j += 8) {
      Pair p[4], uj[4];
      for (int l = 0; l < 4; ++l) {
        p[l] = loadPair(G + j + 2 * l);
        uj[l] = loadPair(u + j + 2 * l);
      }
      for (int q = 0; q <= terms + 1; ++q) {
        double sum = M[q];
        for (int l = 0; l < 4; ++l) {
          sum += lowOf(p[l]);
          sum += highOf(p[l]);
          p[l] = mulPair(p[l], uj[l]);
        }
        M[q] = sum;
      }
    }
    for (; j + 1 < m; j += 2) {
      Pair p = loadPair(G + j);
      const Pair uj = loadPair(u + j);
      for (int q = 0; q <= terms + 1; ++q) {
        M[q] += lowOf(p);
        M[q] += highOf(p);
        p = mulPair(p, uj);
      }
    }
    for (; j < m; ++j) {
      double p = G[j];
      for (int q = 0; q <= terms + 1; ++q) {
        M[q] += p;
        p *= u[j];
      }
    }
    // A, B and their derivatives at t as truncated series (the factorials by recurrence).
    // The four series share their factors f_q = t^q / q! (by the recurrence f_{q+1} = f_q (t / (q +
    // 1))), and dA is B's partial sum before its last term.
    double f[kMaxDegree + 1];
    for (int it = 0; it < 20; ++it) {
      f[0] = 1.0;
      for (int q = 0; q < terms; ++q) f[q + 1] = f[q] * (t / (q + 1));
      double A = 0.0, B = 0.0, dB = 0.0;
      for (int q = 0; q < terms; ++q) {
        A += M[q] * f[q];
        B += M[q + 1] * f[q];
        dB += M[q + 2] * f[q];
      }
      const double dA = B;
      A += M[terms] * f[terms];
      B += M[terms + 1] * f[terms];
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
  const int edegree = std::min(kMaxDegree, x_degree);
  const auto add = [&](double c, int j) {
    w += c;
    const double per_sub_ray = c * r[index[j]].dominance;
    if (per_sub_ray > best) {
      best = per_sub_ray;
      dominant = index[j];
    }
  };
  int j = 0;
  if (t != 0.0) {
    const Pair minus_t = makePair(-t, -t);  // -u t = u (-t), exactly
    for (; j + 7 < m; j += 8) {
      Pair a[4], e[4];
      for (int l = 0; l < 4; ++l) a[l] = mulPair(loadPair(u + j + 2 * l), minus_t);
      expNegPolyN(a, edegree, e);
      for (int l = 0; l < 4; ++l) {
        const Pair c = mulPair(loadPair(G + j + 2 * l), e[l]);
        add(lowOf(c), j + 2 * l);
        add(highOf(c), j + 2 * l + 1);
      }
    }
    for (; j + 1 < m; j += 2) {
      const Pair c = mulPair(loadPair(G + j), expNegPoly2(mulPair(loadPair(u + j), minus_t), edegree));
      add(lowOf(c), j);
      add(highOf(c), j + 1);
    }
  }
  for (; j < m; ++j) add(t == 0.0 ? G[j] : G[j] * expNegPoly(-u[j] * t, edegree), j);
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
  const Pair inv2 = makePair(inv_two_s2, inv_two_s2);
  double x = mean;
  for (int it = 0; it < 30; ++it) {
    double S0 = 0.0, S1 = 0.0, S2 = 0.0;
    const Pair xx = makePair(x, x);
    int k = 0;
    for (; k + 1 < n; k += 2) {
      const Pair u = subPair(makePair(r[k].range, r[k + 1].range), xx);
      const Pair p = mulPair(makePair(r[k].energy, r[k + 1].energy), expNeg2(mulPair(mulPair(u, u), inv2)));
      const Pair pu = mulPair(p, u), puu = mulPair(pu, u);
      S0 += lowOf(p);
      S1 += lowOf(pu);
      S2 += lowOf(puu);
      S0 += highOf(p);
      S1 += highOf(pu);
      S2 += highOf(puu);
    }
    for (; k < n; ++k) {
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
  const auto add = [&](double c, int k) {
    w += c;
    const double per_sub_ray = c * r[k].dominance;
    if (per_sub_ray > best) {
      best = per_sub_ray;
      dominant = k;
    }
  };
  const Pair xx = makePair(x, x);
  int k = 0;
  for (; k + 1 < n; k += 2) {
    const Pair u = subPair(makePair(r[k].range, r[k + 1].range), xx);
    const Pair c = mulPair(makePair(r[k].energy, r[k + 1].energy), expNeg2(mulPair(mulPair(u, u), inv2)));
    add(lowOf(c), k);
    add(highOf(c), k + 1);
  }
  for (; k < n; ++k) {
    const double u = r[k].range - x;
    add(r[k].energy * expNeg(u * u * inv_two_s2), k);
  }
  return {x, w, r[dominant].object_id, r[dominant].sub_ray};
}

}  // namespace mfcalib::sim::detail
