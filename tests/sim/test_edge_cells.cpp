// The cells of local edge refinement (sim/src/lidar/edge_cells.hpp): every edge sub-ray belongs to
// exactly one first-pass sub-ray's cell, the nearest one; the cells' energies are their members';
// the neighbour pairs are each listed once; nearest() is the brute-force nearest.
#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <vector>

#include "../sim/src/lidar/edge_cells.hpp"
#include "mfcalib/core/lidar_model.hpp"
#include "mfcalib/sim/beam.hpp"

using namespace mfcalib;
using namespace mfcalib::sim;

namespace {

BeamSampler sampler(int n, double rim_share) {
  BeamSamplingOptions o;
  o.sub_rays = n;
  o.rim_share = rim_share;
  return BeamSampler(lidarModel("avia").beam, o);
}

/// Indices of the k nearest sites to p by brute force (ties: the lower index).
std::vector<int> bruteNearest(const BeamSampler& s, const Eigen::Vector2d& p, int k) {
  std::vector<std::pair<double, int>> d;
  for (int i = 0; i < s.size(); ++i) d.emplace_back((s.unitOffset(i) - p).squaredNorm(), i);
  std::sort(d.begin(), d.end());
  std::vector<int> out;
  for (int t = 0; t < k; ++t) out.push_back(d[static_cast<std::size_t>(t)].second);
  return out;
}

}  // namespace

TEST(EdgeCells, EveryEdgeSubRayBelongsToItsNearestFirstPassSubRay) {
  const BeamSampler first = sampler(32, 0.0), edge = sampler(256, 0.5);
  const detail::EdgeCells cells(first, edge);
  ASSERT_EQ(cells.cells(), 32);
  std::vector<int> owner(256, -1);
  double total = 0.0;
  for (int i = 0; i < cells.cells(); ++i) {
    double w = 0.0;
    EXPECT_GT(cells.memberCount(i), 0) << "cell " << i;
    for (int t = 0; t < cells.memberCount(i); ++t) {
      const int k = cells.members(i)[t];
      ASSERT_GE(k, 0);
      ASSERT_LT(k, 256);
      EXPECT_EQ(owner[static_cast<std::size_t>(k)], -1) << "edge sub-ray " << k << " in two cells";
      owner[static_cast<std::size_t>(k)] = i;
      w += edge.weight(k);
      if (t > 0) EXPECT_LT(cells.members(i)[t - 1], k);
    }
    EXPECT_NEAR(cells.weight(i), w, 1e-15);
    total += cells.weight(i);
  }
  EXPECT_NEAR(total, 1.0, 1e-12);
  for (int k = 0; k < 256; ++k) {
    ASSERT_NE(owner[static_cast<std::size_t>(k)], -1) << "edge sub-ray " << k << " in no cell";
    EXPECT_EQ(owner[static_cast<std::size_t>(k)], bruteNearest(first, edge.unitOffset(k), 1)[0]);
  }
  // Half the edge sub-rays lie on the rim (2-3 sigma), beyond every first-pass sub-ray but the
  // outermost few: the cells of the 8 outermost hold more of them than those of the 8 innermost.
  std::vector<int> by_radius(32);
  for (int i = 0; i < 32; ++i) by_radius[static_cast<std::size_t>(i)] = i;
  std::sort(by_radius.begin(), by_radius.end(),
            [&](int a, int b) { return first.unitOffset(a).norm() < first.unitOffset(b).norm(); });
  int inner_members = 0, outer_members = 0;
  for (int t = 0; t < 8; ++t) {
    inner_members += cells.memberCount(by_radius[static_cast<std::size_t>(t)]);
    outer_members += cells.memberCount(by_radius[static_cast<std::size_t>(31 - t)]);
  }
  EXPECT_GT(outer_members, 2 * inner_members);
}

TEST(EdgeCells, NeighbourPairsAreListedOnceAndNearestIsTheBruteForceOne) {
  const BeamSampler first = sampler(32, 0.0), edge = sampler(256, 0.5);
  const detail::EdgeCells cells(first, edge);
  const auto& pairs = cells.pairs();
  ASSERT_FALSE(pairs.empty());
  for (std::size_t t = 0; t < pairs.size(); ++t) {
    EXPECT_LT(pairs[t].first, pairs[t].second);
    if (t > 0) EXPECT_LT(pairs[t - 1], pairs[t]);
  }
  // Every site has at least its 6 nearest as neighbours.
  for (int i = 0; i < 32; ++i) {
    int degree = 0;
    for (const auto& [a, b] : pairs) degree += a == i || b == i;
    EXPECT_GE(degree, 6) << "site " << i;
  }
  // The innermost cells are the ones nearest the centre.
  EXPECT_EQ(cells.inner(), bruteNearest(first, Eigen::Vector2d::Zero(), 3));
  // nearest() against brute force, inside the footprint and on the clip ellipse (the probes).
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-3.2, 3.2), a(0.0, 6.283185307179586);
  for (int trial = 0; trial < 2000; ++trial) {
    const double phi = a(rng);
    const Eigen::Vector2d p = trial % 2 == 0 ? Eigen::Vector2d(u(rng), u(rng))
                                             : Eigen::Vector2d(3.0 * std::cos(phi), 3.0 * std::sin(phi));
    for (int k = 1; k <= 4; ++k) {
      std::vector<int> got(static_cast<std::size_t>(k));
      cells.nearest(p, k, got.data());
      EXPECT_EQ(got, bruteNearest(first, p, k)) << "point " << p.transpose() << ", k " << k;
    }
  }
}
