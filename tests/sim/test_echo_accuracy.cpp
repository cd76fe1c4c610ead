// detectEchoes (echo.hpp) against the plain evaluation of its definition: the returns sorted and
// split into clusters more than 6 pulse sigmas apart; a cluster narrower than 0.05 sigma peaks at
// its energy-weighted mean, one narrower than a sigma by Newton from there, a wider one at the
// local maxima of the waveform sampled every sigma / 8, each refined by Newton until it no longer
// moves; every exponential by std::exp. The fast evaluation (degree-adapted polynomials, the Gaussian's recurrence along
// the samples, no sort of a single cluster) must find the same echoes to 1e-9 m and 1e-10 of the
// amplitude, attributed to the same sub-ray, on pulses like the simulator's: one surface, tilted
// planes, the ground at grazing incidence, several surfaces, from 1 to 300 returns.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "mfcalib/sim/echo.hpp"

using namespace mfcalib::sim;

namespace {

struct Reference {
  double sigma;
  double gridStep;
  double value(const std::vector<SubRayReturn>& r, int b, int e, double x) const {
    double w = 0.0;
    for (int k = b; k < e; ++k) w += r[k].energy * std::exp(-0.5 * std::pow((x - r[k].range) / sigma, 2));
    return w;
  }
  double newton(const std::vector<SubRayReturn>& r, int b, int e, double p, double lo, double hi, int iterations) const {
    for (int it = 0; it < iterations; ++it) {
      double d1 = 0.0, d2 = 0.0;
      for (int k = b; k < e; ++k) {
        const double u = r[k].range - p;
        const double g = r[k].energy * std::exp(-0.5 * u * u / (sigma * sigma));
        d1 += g * u / (sigma * sigma);
        d2 += g * (u * u / (sigma * sigma) - 1.0) / (sigma * sigma);
      }
      if (!(d2 < 0.0)) break;
      const double np = std::clamp(p - d1 / d2, lo, hi);
      const bool done = std::abs(np - p) < 1e-12;
      p = np;
      if (done) break;
    }
    return p;
  }
  std::vector<Echo> echoes(std::vector<SubRayReturn> r, double threshold) const {
    std::sort(r.begin(), r.end(), [](const SubRayReturn& a, const SubRayReturn& b) { return a.range < b.range; });
    std::vector<Echo> out;
    const int n = static_cast<int>(r.size());
    int b = 0;
    for (int k = 1; k <= n; ++k) {
      if (k < n && r[k].range - r[k - 1].range <= 6.0 * sigma) continue;
      const double lo = r[b].range, hi = r[k - 1].range;
      double e = 0.0, er = 0.0;
      for (int j = b; j < k; ++j) {
        e += r[j].energy;
        er += r[j].energy * r[j].range;
      }
      std::vector<double> peaks;
      if (hi - lo < 0.05 * sigma) {
        peaks.push_back(er / e);
      } else if (hi - lo < sigma) {
        peaks.push_back(newton(r, b, k, er / e, lo, hi, 8));
      } else {
        const double h = gridStep * sigma;
        const int m = static_cast<int>(std::ceil((hi - lo) / h)) + 1;
        const double step = (hi - lo) / (m - 1);
        for (int i = 0; i < m; ++i) {
          const double x = lo + i * step;
          const double prev = value(r, b, k, x - step), cur = value(r, b, k, x), next = value(r, b, k, x + step);
          if (cur >= prev && cur > next) peaks.push_back(newton(r, b, k, x, x - step, x + step, 50));
        }
      }
      for (double p : peaks) {
        Echo echo{p, value(r, b, k, p), 0, -1};
        double best = -1.0;
        for (int j = b; j < k; ++j) {
          const double c = r[j].energy * std::exp(-0.5 * std::pow((r[j].range - p) / sigma, 2));
          if (c > best) {
            best = c;
            echo.object_id = r[j].object_id;
            echo.dominant_sub_ray = r[j].sub_ray;
          }
        }
        if (echo.amplitude >= threshold) out.push_back(echo);
      }
      b = k;
    }
    if (out.size() > 8) out.resize(8);
    return out;
  }
};

/// A pulse of n returns: `surfaces` surfaces at random ranges, each spread over a random span up to
/// max_span (at least min_span).
std::vector<SubRayReturn> randomPulse(std::mt19937& rng, int n, int surfaces, double max_span, double min_span = 0.0) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::vector<double> centre(static_cast<std::size_t>(surfaces)), span(centre.size()), energy(centre.size());
  for (int s = 0; s < surfaces; ++s) {
    centre[static_cast<std::size_t>(s)] = 2.0 + 60.0 * unit(rng);
    span[static_cast<std::size_t>(s)] = min_span + (max_span - min_span) * unit(rng) * (min_span > 0 ? 1.0 : unit(rng));
    energy[static_cast<std::size_t>(s)] = 1e-5 * std::exp(4.0 * unit(rng));
  }
  if (surfaces > 1 && unit(rng) < 0.5) centre[1] = centre[0] + 3.0 * unit(rng);  // close together: merged or split
  std::vector<SubRayReturn> r;
  for (int k = 0; k < n; ++k) {
    const auto s = static_cast<std::size_t>(k % surfaces);
    r.push_back({centre[s] + span[s] * (unit(rng) - 0.5), energy[s] * (0.5 + unit(rng)) / n,
                 static_cast<std::uint32_t>(s + 1), k});
  }
  return r;
}

}  // namespace

TEST(EchoAccuracy, TheFastEvaluationFindsTheDefinitionsEchoes) {
  EchoOptions o;
  o.detection_threshold = 1e-7;
  const Reference ref{o.rangeSigmaM(), o.grid_step_sigmas};
  const double s = o.rangeSigmaM();
  std::mt19937 rng(7);
  int compared = 0, by_kind[5] = {0, 0, 0, 0, 0};
  for (int trial = 0; trial < 7500; ++trial) {
    // One surface, a tilted plane, the ground at grazing incidence, several surfaces, and spans of
    // 1 to 2 sigma (one peak, found without samples).
    const int kind = trial % 5;
    const double max_span = kind == 0 ? 0.05 * s : kind == 1 ? 1.2 * s : kind == 2 ? 20.0 : kind == 3 ? 1.5 * s : 2.0 * s;
    const int surfaces = kind == 3 ? 2 + trial % 3 : 1;
    const int n = (kind == 4 ? 2 : 1) + static_cast<int>(rng() % 300);
    std::vector<SubRayReturn> r = randomPulse(rng, n, surfaces, max_span, kind == 4 ? 1.0 * s : 0.0);
    if (kind == 4) {  // clumps of very unequal energies, the extremes included
      std::uniform_real_distribution<double> unit(0.0, 1.0);
      for (SubRayReturn& x : r) x.energy *= std::exp(6.0 * unit(rng));
    }
    const std::vector<Echo> expected = ref.echoes(r, o.detection_threshold);
    std::vector<Echo> got;
    detectEchoes(r, o, &got);
    ASSERT_EQ(got.size(), expected.size()) << "trial " << trial;
    for (std::size_t e = 0; e < got.size(); ++e) {
      EXPECT_NEAR(got[e].range, expected[e].range, 1e-9) << "trial " << trial;
      EXPECT_NEAR(got[e].amplitude, expected[e].amplitude, 1e-10 * expected[e].amplitude) << "trial " << trial;
      EXPECT_EQ(got[e].dominant_sub_ray, expected[e].dominant_sub_ray) << "trial " << trial;
      EXPECT_EQ(got[e].object_id, expected[e].object_id) << "trial " << trial;
      ++compared;
      ++by_kind[kind];
    }
  }
  std::printf("compared %d echoes (%d one surface, %d tilted, %d grazing, %d several surfaces, %d 1-2 sigma)\n",
              compared, by_kind[0], by_kind[1], by_kind[2], by_kind[3], by_kind[4]);
  EXPECT_GT(compared, 7500);
}
