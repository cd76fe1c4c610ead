// The progressive order of the edge sub-rays and the prefix weights (edge_schedule.hpp).
#include "lidar/edge_schedule.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace mfcalib::sim::detail {
namespace {

/// The sub-rays' positions in an equal-energy picture of the footprint, where every part holds
/// energy in proportion to its area: the core (radius < rim_sigmas) onto the unit disc, the rim
/// onto the annulus [2/3, 1] (the proportions of 2 to 3 sigma), each by the energy inside the
/// sub-ray's radius, at its angle. Spread evenly there, a prefix's sub-rays hold equal shares.
std::vector<Eigen::Vector2d> equalEnergyPositions(const BeamSampler& s) {
  const auto mass = [](double rho) { return 1.0 - std::exp(-0.5 * rho * rho); };
  const int n = s.size(), n_core = s.rimBegin();
  double core_max = 0.0, rim_min = 1.0, rim_max = 0.0;
  for (int k = 0; k < n; ++k) {
    const double m = mass(s.unitOffset(k).norm());
    if (k < n_core) core_max = std::max(core_max, m);
    else {
      rim_min = std::min(rim_min, m);
      rim_max = std::max(rim_max, m);
    }
  }
  // The families' energy ranges from the strata's own extremes, widened by half a stratum so that
  // no sub-ray sits on a boundary.
  const double core_hi = n_core > 0 ? core_max * (n_core + 0.0) / (n_core - 0.5) : 1.0;
  const double rim_half = n > n_core ? 0.5 * (rim_max - rim_min) / std::max(1, n - n_core - 1) : 0.0;
  const double rim_lo = rim_min - rim_half, rim_hi = rim_max + rim_half;
  constexpr double kInner = 2.0 / 3.0;
  std::vector<Eigen::Vector2d> q(static_cast<std::size_t>(n));
  for (int k = 0; k < n; ++k) {
    const Eigen::Vector2d& p = s.unitOffset(k);
    const double rho = p.norm(), m = mass(rho);
    double r = 0.0;
    if (k < n_core) r = std::sqrt(std::clamp(m / core_hi, 0.0, 1.0));
    else {
      const double t = rim_hi > rim_lo ? std::clamp((m - rim_lo) / (rim_hi - rim_lo), 0.0, 1.0) : 0.5;
      r = std::sqrt(kInner * kInner + (1.0 - kInner * kInner) * t);
    }
    q[static_cast<std::size_t>(k)] = rho > 0.0 ? Eigen::Vector2d(p * (r / rho)) : Eigen::Vector2d::Zero();
  }
  return q;
}

/// Greedy farthest-point order of sampler indices [begin, end) in the equal-energy picture: start
/// at `begin` (the family's innermost stratum), then always the point farthest from those taken
/// (ties: the lower index).
std::vector<int> farthestPointOrder(const std::vector<Eigen::Vector2d>& q, int begin, int end) {
  std::vector<int> order;
  const int m = end - begin;
  if (m <= 0) return order;
  std::vector<double> d2(static_cast<std::size_t>(m), std::numeric_limits<double>::infinity());
  std::vector<bool> taken(static_cast<std::size_t>(m), false);
  int next = 0;
  for (int t = 0; t < m; ++t) {
    order.push_back(begin + next);
    taken[static_cast<std::size_t>(next)] = true;
    const Eigen::Vector2d& p = q[static_cast<std::size_t>(begin + next)];
    int best = -1;
    double best_d2 = -1.0;
    for (int k = 0; k < m; ++k) {
      if (taken[static_cast<std::size_t>(k)]) continue;
      double& dk = d2[static_cast<std::size_t>(k)];
      dk = std::min(dk, (q[static_cast<std::size_t>(begin + k)] - p).squaredNorm());
      if (dk > best_d2) {
        best_d2 = dk;
        best = k;
      }
    }
    next = best;
  }
  return order;
}

}  // namespace

EdgeSchedule::EdgeSchedule(const BeamSampler& sampler) {
  const int n = sampler.size(), n_core = sampler.rimBegin();
  const std::vector<Eigen::Vector2d> q = equalEnergyPositions(sampler);
  const std::vector<int> core = farthestPointOrder(q, 0, n_core);
  const std::vector<int> rim = farthestPointOrder(q, n_core, n);
  // Interleave in proportion: after s slots, round(s n_core / n) of them from the core.
  std::size_t taken_core = 0, taken_rim = 0;
  for (int s = 1; s <= n; ++s) {
    const auto want_core = static_cast<std::size_t>((static_cast<long long>(s) * n_core + n / 2) / n);
    if (taken_core < want_core && taken_core < core.size()) order_.push_back(core[taken_core++]);
    else if (taken_rim < rim.size()) order_.push_back(rim[taken_rim++]);
    else order_.push_back(core[taken_core++]);
  }
  slot_.assign(static_cast<std::size_t>(n), 0);
  for (int s = 0; s < n; ++s) slot_[static_cast<std::size_t>(order_[static_cast<std::size_t>(s)])] = s;

  for (int m = kEdgeBatch; m < n; m *= 2) sizes_.push_back(m);
  sizes_.push_back(n);
  for (int size : sizes_) {
    std::vector<double> w(static_cast<std::size_t>(size), 0.0);
    if (size == n) {
      for (int s = 0; s < n; ++s) w[static_cast<std::size_t>(s)] = sampler.weight(order_[static_cast<std::size_t>(s)]);
    } else {
      // Each sub-ray of the full set gives its energy to the nearest slot of the prefix in its family.
      for (int k = 0; k < n; ++k) {
        const bool k_core = k < n_core;
        int best = -1;
        double best_d2 = std::numeric_limits<double>::infinity();
        for (int s = 0; s < size; ++s) {
          const int j = order_[static_cast<std::size_t>(s)];
          if ((j < n_core) != k_core) continue;
          const double d2 = (q[static_cast<std::size_t>(j)] - q[static_cast<std::size_t>(k)]).squaredNorm();
          if (d2 < best_d2) {
            best_d2 = d2;
            best = s;
          }
        }
        if (best >= 0) w[static_cast<std::size_t>(best)] += sampler.weight(k);
      }
    }
    weights_.push_back(std::move(w));
  }
}

}  // namespace mfcalib::sim::detail
