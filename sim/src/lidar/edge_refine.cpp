// Edge refinement of one pulse, checkpoint by checkpoint until its echoes are settled
// (lidar_internal.hpp, edge_schedule.hpp).
//
// Why it may stop early: most refined pulses straddle an edge between two surfaces that both fill
// a good part of the footprint; their echoes are fixed by where the edge cuts the footprint, which
// 32 or 64 well spread sub-rays already say to within a few percent of the energy. Why it must not
// always: where the echo hangs on the footprint's tail (a bright foreground against the sky, seen
// only by the rim) or on the detection threshold, two small prefixes can agree (both see nothing,
// or both an echo at the threshold) and the full set still differ; so such a pulse goes on.
#include <algorithm>
#include <cmath>
#include <cstdint>

#include "lidar/lidar_internal.hpp"

namespace mfcalib::sim::detail {
namespace {

constexpr int kMaxObjects = 8;  // objects a pulse's first pass tracks (beyond: the first 8)
// Two echoes whose amplitudes are within this fraction of each other are a near tie for the
// strongest: 32-128 sub-rays estimate an amplitude ratio to 10-20 %, so which one is reported is left
// to the whole set (on a board before a bright wall the inflation ends where that choice flips).
constexpr double kTieMargin = 0.25;

/// Distinct objects hit among hits[0..n) added to ids (at most kMaxObjects).
void addObjects(const Hit* hits, int n, std::uint32_t* ids, int* count) {
  for (int k = 0; k < n; ++k) {
    if (!hits[k].hit) continue;
    const std::uint32_t id = hits[k].object_id;
    if (std::find(ids, ids + *count, id) != ids + *count) continue;
    if (*count == kMaxObjects) return;
    ids[(*count)++] = id;
  }
}

/// Has every object in ids been hit by a slot of the prefix?
bool allHit(const Hit* hits, int n, const std::uint32_t* ids, int count) {
  for (int i = 0; i < count; ++i) {
    bool found = false;
    for (int k = 0; k < n && !found; ++k) found = hits[k].hit && hits[k].object_id == ids[i];
    if (!found) return false;
  }
  return true;
}

/// The prefix's returns: slots [0, m) with the checkpoint's weights w (sub_ray: the sampler index).
void prefixReturns(const LidarContext& c, int m, const double* w, LidarScratch& s) {
  s.returns.clear();
  const int* order = c.edge_schedule.order();
  for (int j = 0; j < m; ++j) {
    const Hit& h = s.edge_hits[static_cast<std::size_t>(j)];
    if (!h.hit || !(h.distance > 0.0f)) continue;
    const double r = h.distance;
    const double e = w[j] * s.edge_x[static_cast<std::size_t>(j)] / (r * r);
    if (e > 0.0) s.returns.push_back(SubRayReturn{r, e, h.object_id, order[j]});
  }
}

/// The full set's returns in the sampler's order with its weights: the returns (and so the echoes)
/// of the pulse refined with all edge sub-rays at once, bit for bit.
void fullReturns(const LidarContext& c, LidarScratch& s) {
  s.returns.clear();
  const int n = c.edge_schedule.size();
  for (int k = 0; k < n; ++k) {
    const auto j = static_cast<std::size_t>(c.edge_schedule.slotOf(k));
    const Hit& h = s.edge_hits[j];
    if (!h.hit || !(h.distance > 0.0f)) continue;
    const double r = h.distance;
    const double e = c.edge_sampler.weight(k) * s.edge_x[j] / (r * r);
    if (e > 0.0) s.returns.push_back(SubRayReturn{r, e, h.object_id, k});
  }
}

/// Are the echoes settled against the previous checkpoint's: the same count and the same reported
/// ones (the return mode's choice), each of those with the same object, a range within
/// settle_range_m and an amplitude within settle_amplitude of its own; no echo below twice the
/// detection threshold, no other echo within kTieMargin of the strongest (which one is reported
/// may yet change), and no object's energy near the threshold apart from the echoes (an
/// echo of its own may come or go)? Unreported echoes only count: their amplitudes rest on a few
/// sub-rays.
bool settled(const LidarContext& c, const std::vector<Echo>& prev, const std::vector<Echo>& cur,
             const std::vector<SubRayReturn>& returns, std::vector<int>* prev_sel, std::vector<int>* cur_sel) {
  if (prev.size() != cur.size()) return false;
  const double threshold = c.echo.detection_threshold;
  for (const Echo& e : cur)
    if (e.amplitude < 2.0 * threshold) return false;
  selectReturns(prev, c.options.return_mode, prev_sel);
  selectReturns(cur, c.options.return_mode, cur_sel);
  if (*prev_sel != *cur_sel) return false;
  // The strongest echo nearly tied with another: more sub-rays may hand the point to the other surface.
  if (c.options.return_mode != ReturnMode::kFirst) {
    double strongest = 0.0;
    for (const Echo& e : cur) strongest = std::max(strongest, e.amplitude);
    int close = 0;
    for (const Echo& e : cur) close += e.amplitude >= (1.0 - kTieMargin) * strongest;
    if (close > 1) return false;
  }
  for (int i : *cur_sel) {
    const Echo &a = prev[static_cast<std::size_t>(i)], &b = cur[static_cast<std::size_t>(i)];
    if (a.object_id != b.object_id) return false;
    if (!(std::abs(a.range - b.range) <= c.settle_range_m)) return false;
    if (!(std::abs(a.amplitude - b.amplitude) <= c.settle_amplitude * b.amplitude)) return false;
  }
  // An object whose energy is near the threshold and whose returns lie apart from every echo
  // (3 pulse range sigmas): an echo of its own may come or go with more sub-rays.
  std::uint32_t ids[kMaxObjects];
  double energy[kMaxObjects] = {}, moment[kMaxObjects] = {};
  int count = 0;
  for (const SubRayReturn& r : returns) {
    int i = static_cast<int>(std::find(ids, ids + count, r.object_id) - ids);
    if (i == count) {
      if (count == kMaxObjects) return false;
      ids[count++] = r.object_id;
    }
    energy[i] += r.energy;
    moment[i] += r.energy * r.range;
  }
  const double apart = 3.0 * c.echo.rangeSigmaM();
  for (int i = 0; i < count; ++i) {
    if (!(energy[i] >= 0.25 * threshold && energy[i] < 2.0 * threshold)) continue;
    const double range = moment[i] / energy[i];
    bool near_echo = false;
    for (const Echo& e : cur) near_echo = near_echo || std::abs(e.range - range) <= apart;
    if (!near_echo) return false;
  }
  return true;
}

}  // namespace

void refinePulse(const LidarContext& c, const PulseDirection& pulse, std::uint64_t index, const Hit& central,
                 const Hit* first_hits, int n_first, StageClock& clock, LidarScratch& s, TaskOutput& out) {
  const EdgeSchedule& schedule = c.edge_schedule;
  std::uint32_t seen[kMaxObjects];
  int n_seen = 0;
  addObjects(&central, 1, seen, &n_seen);
  addObjects(first_hits, n_first, seen, &n_seen);
  ++out.refined;
  int traced = 0;
  bool have_prev = false;
  for (int i = 0; i < schedule.checkpoints(); ++i) {
    clock.lap(&s.nanos.echo);
    const int m = schedule.checkpointSize(i);
    const int batch = m - traced;
    c.edge_sampler.directionsOf(pulse.direction, c.options.seed, index, schedule.order() + traced, batch,
                                s.edge_dirs.data() + traced);
    for (int j = traced; j < m; ++j)
      s.edge_rays[static_cast<std::size_t>(j)] = c.ray(s.edge_dirs[static_cast<std::size_t>(j)]);
    clock.lap(&s.nanos.beam);
    c.caster.intersect(s.edge_rays.data() + traced, s.edge_hits.data() + traced, static_cast<std::size_t>(batch));
    clock.lap(&s.nanos.trace);
    out.rays += static_cast<std::uint64_t>(batch);
    out.edge_rays += static_cast<std::uint64_t>(batch);
    c.caster.reflectivities(s.edge_hits.data() + traced, static_cast<std::size_t>(batch), s.rho.data() + traced,
                            s.retro.get() + traced);
    for (int j = traced; j < m; ++j) {
      const auto u = static_cast<std::size_t>(j);
      const Hit& h = s.edge_hits[u];
      const double rho = s.rho[u];
      const double cos_i = std::abs(h.normal.dot(s.edge_rays[u].direction));
      s.edge_x[u] = s.retro[u] ? rho * c.options.retro_gain : rho * cos_i;
    }
    traced = m;
    if (m == schedule.size()) {
      fullReturns(c, s);
      detectEchoes(s.returns, c.echo, &s.echoes);
      return;
    }
    // A surface the first pass hit and no edge sub-ray yet: the echo there is still to come.
    if (!allHit(s.edge_hits.data(), m, seen, n_seen)) {
      have_prev = false;
      continue;
    }
    prefixReturns(c, m, schedule.weights(i), s);
    detectEchoes(s.returns, c.echo, &s.echoes);
    if (have_prev && settled(c, s.prev_echoes, s.echoes, s.returns, &s.prev_selected, &s.selected)) {
      ++out.settled;
      return;
    }
    std::swap(s.prev_echoes, s.echoes);
    have_prev = true;
  }
}

}  // namespace mfcalib::sim::detail
