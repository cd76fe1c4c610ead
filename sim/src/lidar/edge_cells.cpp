// Local edge refinement (edge_cells.hpp): the cells, built once, and a refined pulse traced cell by
// cell where its first pass disagrees.
#include "lidar/edge_cells.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "lidar/lidar_internal.hpp"

namespace mfcalib::sim::detail {
namespace {

constexpr int kNeighbours = 6;  // nearest first-pass sub-rays a cell is compared with
constexpr int kInner = 3;       // cells compared with the central ray
constexpr int kProbeCells = 2;  // cells compared with each probe

/// Do two rays' hits lie on one surface, judged from a's: both miss, or both hit the same object
/// and b's hit lies within the straddle range of a's plane along b's ray (the pulse-level test of
/// lidar_task.cpp, straddlesEdge, between neighbours instead of against the central ray).
bool agree(const LidarContext& c, const Ray& ra, const Hit& ha, const Ray& rb, const Hit& hb) {
  if (!ha.hit || !hb.hit) return ha.hit == hb.hit;
  if (ha.object_id != hb.object_id) return false;
  const float n_dot_a = ha.normal.dot(ra.direction), n_dot_b = ha.normal.dot(rb.direction);
  const float expected = std::abs(n_dot_b) > 1e-4f ? ha.distance * n_dot_a / n_dot_b : ha.distance;
  return std::abs(hb.distance - expected) <= c.straddle_range_m;
}

}  // namespace

EdgeCells::EdgeCells(const BeamSampler& first, const BeamSampler& edge) {
  const int n = first.size(), m = edge.size();
  for (int i = 0; i < n; ++i) sites_.push_back(first.unitOffset(i));
  for (int i = 0; i < n; ++i) by_radius_.push_back(i);
  std::stable_sort(by_radius_.begin(), by_radius_.end(), [&](int a, int b) {
    return sites_[static_cast<std::size_t>(a)].squaredNorm() > sites_[static_cast<std::size_t>(b)].squaredNorm();
  });
  std::vector<std::vector<int>> members(static_cast<std::size_t>(n));
  weight_.assign(static_cast<std::size_t>(n), 0.0);
  extent_.assign(static_cast<std::size_t>(n), 0.0);
  for (int k = 0; k < m; ++k) {
    int cell = 0;
    nearest(edge.unitOffset(k), 1, &cell);
    const auto u = static_cast<std::size_t>(cell);
    members[u].push_back(k);
    weight_[u] += edge.weight(k);
    extent_[u] = std::max(extent_[u], (edge.unitOffset(k) - sites_[u]).norm());
  }
  member_begin_.push_back(0);
  for (const std::vector<int>& v : members) {
    members_.insert(members_.end(), v.begin(), v.end());
    member_begin_.push_back(static_cast<int>(members_.size()));
  }
  // Each site's kNeighbours nearest, made symmetric: the pairs, each once.
  for (int i = 0; i < n; ++i) {
    std::vector<std::pair<double, int>> d;
    for (int j = 0; j < n; ++j)
      if (j != i) d.emplace_back((sites_[static_cast<std::size_t>(j)] - sites_[static_cast<std::size_t>(i)]).squaredNorm(), j);
    const int k = std::min(kNeighbours, n - 1);
    std::partial_sort(d.begin(), d.begin() + k, d.end());
    for (int t = 0; t < k; ++t) {
      const int j = d[static_cast<std::size_t>(t)].second;
      pairs_.emplace_back(std::min(i, j), std::max(i, j));
    }
  }
  std::sort(pairs_.begin(), pairs_.end());
  pairs_.erase(std::unique(pairs_.begin(), pairs_.end()), pairs_.end());
  inner_.resize(static_cast<std::size_t>(std::min(kInner, n)));
  nearest(Eigen::Vector2d::Zero(), static_cast<int>(inner_.size()), inner_.data());
}

void EdgeCells::nearest(const Eigen::Vector2d& p, int k, int* out) const {
  // The sites from the outermost inwards, kept in the k best by insertion (ties: the lower index);
  // a site at radius rho lies at least |p| - rho from p, so once that exceeds the k-th best
  // distance no site further in can enter (the probes, on the clip ellipse, stop after a few).
  double best[4];
  int filled = 0;
  k = std::min({k, 4, cells()});
  const double pn = p.norm();
  for (int i : by_radius_) {
    const Eigen::Vector2d& s = sites_[static_cast<std::size_t>(i)];
    const double gap = pn - s.norm();
    if (filled == k && gap > 0.0 && gap * gap > best[k - 1]) break;
    const double d = (s - p).squaredNorm();
    int pos = filled;
    while (pos > 0 && (d < best[pos - 1] || (d == best[pos - 1] && i < out[pos - 1]))) --pos;
    if (pos >= k) continue;
    for (int t = std::min(filled, k - 1); t > pos; --t) {
      best[t] = best[t - 1];
      out[t] = out[t - 1];
    }
    best[pos] = d;
    out[pos] = i;
    filled = std::min(filled + 1, k);
  }
}

int localEdgeSelection(const LidarContext& c, std::uint64_t index, const Ray& central_ray, const Hit& central,
                       const Ray* first_rays, const Hit* first_hits, LidarScratch& s) {
  const EdgeCells& cells = c.edge_cells;
  const int n = cells.cells();
  char* mixed = s.cell_mixed.data();
  std::fill(mixed, mixed + n, 0);
  // Neighbours that disagree, each judged from either one's plane: both cells may hold the edge.
  for (const auto& [i, j] : cells.pairs()) {
    if (mixed[i] && mixed[j]) continue;
    if (!agree(c, first_rays[i], first_hits[i], first_rays[j], first_hits[j]) ||
        !agree(c, first_rays[j], first_hits[j], first_rays[i], first_hits[i]))
      mixed[i] = mixed[j] = 1;
  }
  for (int i : cells.inner())
    if (!agree(c, first_rays[i], first_hits[i], central_ray, central)) mixed[i] = 1;
  // The probes sit at fixed angles of the footprint (groupRays); the spiral turns per pulse, so
  // each probe's place among the cells is found in the spiral's frame.
  double cr = 1.0, sr = 0.0;
  c.sampler.rotation(c.options.seed, index, &cr, &sr);
  for (int p = 0; p < kProbes; ++p) {
    const Eigen::Vector2d q(c.probe_unit_v[p], c.probe_unit_h[p]);
    const Eigen::Vector2d in_spiral(cr * q.x() + sr * q.y(), -sr * q.x() + cr * q.y());
    int near[kProbeCells];
    cells.nearest(in_spiral, kProbeCells, near);
    for (int i : near)
      if (!agree(c, first_rays[i], first_hits[i], first_rays[n + p], first_hits[n + p])) mixed[i] = 1;
  }
  // The edge sub-rays of the mixed cells, cell after cell.
  int m = 0;
  for (int i = 0; i < n; ++i) {
    if (!mixed[i]) continue;
    const int* k = cells.members(i);
    for (int t = 0; t < cells.memberCount(i); ++t) s.edge_which[static_cast<std::size_t>(m++)] = k[t];
  }
  return m;
}

void localEdgeRays(const LidarContext& c, const PulseDirection& pulse, std::uint64_t index, int m, LidarScratch& s) {
  c.edge_sampler.directionsOf(pulse.direction, c.options.seed, index, s.edge_which.data(), m, s.edge_dirs.data());
  for (int j = 0; j < m; ++j) s.edge_rays[static_cast<std::size_t>(j)] = c.ray(s.edge_dirs[static_cast<std::size_t>(j)]);
}

void refinePulseLocal(const LidarContext& c, const PulseDirection& pulse, std::uint64_t index, const Ray& central_ray,
                      const Hit& central, const Ray* first_rays, const Hit* first_hits, StageClock& clock,
                      LidarScratch& s, TaskOutput& out) {
  const EdgeCells& cells = c.edge_cells;
  const int n = cells.cells();
  const char* mixed = s.cell_mixed.data();
  const int m = localEdgeSelection(c, index, central_ray, central, first_rays, first_hits, s);
  ++out.refined;
  clock.lap(&s.nanos.echo);
  localEdgeRays(c, pulse, index, m, s);
  clock.lap(&s.nanos.beam);
  c.caster.intersect(s.edge_rays.data(), s.edge_hits.data(), static_cast<std::size_t>(m));
  clock.lap(&s.nanos.trace);
  out.rays += static_cast<std::uint64_t>(m);
  out.edge_rays += static_cast<std::uint64_t>(m);
  // Energies (lidar_task.cpp, pulseReturns): weight x reflectivity x cos(incidence) (or x retro_gain)
  // / range^2; a whole cell's weight on its first-pass sub-ray where it was not traced again.
  c.caster.reflectivities(s.edge_hits.data(), static_cast<std::size_t>(m), s.rho.data(), s.retro.get());
  for (int j = 0; j < m; ++j) {
    const auto u = static_cast<std::size_t>(j);
    const double cos_i = std::abs(s.edge_hits[u].normal.dot(s.edge_rays[u].direction));
    s.edge_x[u] = s.retro[u] ? s.rho[u] * c.options.retro_gain : s.rho[u] * cos_i;
  }
  // The edge sub-rays' reflectivities are in edge_x: the buffers take the first pass's.
  c.caster.reflectivities(first_hits, static_cast<std::size_t>(n), s.rho.data(), s.retro.get());
  s.returns.clear();
  const auto add = [&](const Hit& h, double weight, double x, int sub_ray, float dominance, float slack) {
    if (!h.hit || !(h.distance > 0.0f)) return;
    const double r = h.distance;
    const double e = weight * x / (r * r);
    if (e > 0.0) s.returns.push_back(SubRayReturn{r, e, h.object_id, sub_ray, dominance, slack});
  };
  int j = 0;
  for (int i = 0; i < n; ++i) {
    if (mixed[i]) {
      for (int t = 0; t < cells.memberCount(i); ++t, ++j) {
        const int k = s.edge_which[static_cast<std::size_t>(j)];
        add(s.edge_hits[static_cast<std::size_t>(j)], c.edge_sampler.weight(k), s.edge_x[static_cast<std::size_t>(j)], k,
            1.0f, 0.0f);
      }
      continue;
    }
    const Hit& h = first_hits[i];
    const double rho = s.rho[static_cast<std::size_t>(i)];
    const double cos_i = std::abs(h.normal.dot(first_rays[i].direction));
    const double x = s.retro[static_cast<std::size_t>(i)] ? rho * c.options.retro_gain : rho * cos_i;
    // Its members' ranges reach r sigma extent tan(incidence) from its own on the cell's plane (the
    // labels' allowance, lidar_task.cpp).
    const auto slack = static_cast<float>(h.distance * c.beam_sigma_max * cells.extent(i) * footprintTan(cos_i));
    // The cell's members are the edge sampler's indices; the first-pass sub-ray standing for them
    // is named by its first member.
    const int members = cells.memberCount(i);
    add(h, cells.weight(i), x, members > 0 ? cells.members(i)[0] : 0, members > 1 ? 1.0f / static_cast<float>(members) : 1.0f,
        slack);
  }
  detectEchoes(s.returns, c.echo, &s.echoes);
}

}  // namespace mfcalib::sim::detail
