// One task of the LiDAR simulator (lidar_internal.hpp): pulses -> sub-rays -> waveform echoes ->
// labelled points.
#include <algorithm>
#include <Eigen/Geometry>
#include <cmath>
#include <limits>

#include "lidar/lidar_internal.hpp"
#include "mfcalib/sim/random.hpp"

namespace mfcalib::sim::detail {
namespace {

int labelFor(const LidarContext& c, double echo_range, const Hit& central, const Eigen::Vector3f& central_dir,
             const std::vector<SubRayReturn>& returns) {
  const double tol = c.options.label_tolerance_m;
  double rc = std::numeric_limits<double>::infinity();
  if (central.hit) {
    rc = central.distance;
    const double tol_c =
        tol + 3.0 * rc * c.beam_sigma_max * footprintTan(std::abs(central.normal.dot(central_dir)));
    if (std::abs(echo_range - rc) <= tol_c) return kLabelTrue;
  }
  // The nearest sub-ray hit in range decides which surface the echo belongs to (a return standing
  // for several sub-rays, local refinement's, reaches as far as their ranges do).
  double best = std::numeric_limits<double>::infinity(), best_range = 0.0;
  for (const SubRayReturn& r : returns) {
    const double d = std::abs(r.range - echo_range) - static_cast<double>(r.range_slack_m);
    if (d < best) {
      best = d;
      best_range = r.range;
    }
  }
  if (!(best <= tol)) return kLabelBleeding;
  return best_range < rc ? kLabelInflation : kLabelErosion;
}

/// The returns of a pulse's n sub-rays into s.returns.
void pulseReturns(const LidarContext& c, const Ray* sub_rays, const Hit* sub_hits, const double* weights, int n_sub,
                  LidarScratch& s) {
  s.returns.clear();
  c.caster.reflectivities(sub_hits, static_cast<std::size_t>(n_sub), s.rho.data(), s.retro.get());
  for (int k = 0; k < n_sub; ++k) {
    const Hit& h = sub_hits[k];
    if (!h.hit || !(h.distance > 0.0f)) continue;
    const bool retro = s.retro[static_cast<std::size_t>(k)];
    const double rho = s.rho[static_cast<std::size_t>(k)];
    const double r = h.distance;
    const double cos_i = std::abs(h.normal.dot(sub_rays[k].direction));
    // Equal-weight sampling (beam.hpp): every pulse has the same weights, 1 / N.
    const double e = weights[k] * (retro ? rho * c.options.retro_gain : rho * cos_i) / (r * r);
    if (e > 0.0) {
      SubRayReturn& ret = s.returns.emplace_back();
      ret.range = r;
      ret.energy = e;
      ret.object_id = h.object_id;
      ret.sub_ray = k;
    }
  }
}

void processPulse(const LidarContext& c, std::uint64_t index, const PulseDirection& pulse, const Hit& central,
                  const Ray* sub_rays, const Hit* sub_hits, const double* weights, int n_sub, LidarScratch& s,
                  TaskOutput& out) {
  pulseReturns(c, sub_rays, sub_hits, weights, n_sub, s);
  detectEchoes(s.returns, c.echo, &s.echoes);
  emitPoints(c, index, pulse, central, s, out);
}

}  // namespace

void emitPoints(const LidarContext& c, std::uint64_t index, const PulseDirection& pulse, const Hit& central,
                LidarScratch& s, TaskOutput& out) {
  selectReturns(s.echoes, c.options.return_mode, &s.selected);
  if (s.echoes.size() > 1) ++out.multi_echo;
  const Eigen::Vector3f d = pulse.direction.cast<float>();
  const Eigen::Vector3f dw = c.R_world_lidar * d;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const Eigen::Vector3f ps = central.hit ? Eigen::Vector3f(d * central.distance) : Eigen::Vector3f(nan, nan, nan);
  int emitted = 0;
  for (int j : s.selected) {
    const Echo& e = s.echoes[static_cast<std::size_t>(j)];
    if (e.range < c.model.min_range_m || e.range > c.model.max_range_m) continue;
    RandomStream rng(c.options.seed, index, /*purpose=*/2 + static_cast<std::uint64_t>(emitted));
    const double noisy = e.range + c.range_sigma * rng.normal();
    LidarPoint p;
    p.p = d * static_cast<float>(noisy);
    p.p0 = d * static_cast<float>(e.range);
    p.ps = ps;
    p.intensity = static_cast<float>(livoxReflectivityByte(e.amplitude, e.range, c.options.retro_gain));
    p.time = pulse.time_s;
    p.object = e.object_id;
    p.label = static_cast<std::uint8_t>(labelFor(c, e.range, central, dw, s.returns));
    p.echoes = static_cast<std::uint8_t>(std::min<std::size_t>(s.echoes.size(), 255));
    p.return_index = static_cast<std::uint8_t>(emitted);
    p.channel = static_cast<std::uint8_t>(std::min(pulse.channel, 255));
    out.points.push_back(p);
    ++emitted;
  }
  if (emitted == 0) ++out.no_echo;
}

/// Do the sub-rays (or probes) straddle an edge: some hit and some miss, more than one object, or a
/// hit off the plane of the central ray's hit by more than the pulse's range resolution
/// (straddle_range_m: 3 range sigmas, 0.76 m for the Avia)? The plane, not the central range, is the
/// reference because a surface seen at grazing incidence (the ground 20 m out) spreads its sub-rays
/// over metres of range without any edge in the footprint; a crease (a crate's front face and lid,
/// one object) leaves the plane.
bool straddlesEdge(const LidarContext& c, const Ray& central_ray, const Hit& central, const Ray* rays, const Hit* hits,
                   int n) {
  if (!central.hit) {
    for (int k = 0; k < n; ++k)
      if (hits[k].hit) return true;
    return false;
  }
  const float n_dot_c = central.normal.dot(central_ray.direction);
  for (int k = 0; k < n; ++k) {
    const Hit& h = hits[k];
    if (!h.hit || h.object_id != central.object_id) return true;
    const float n_dot_k = central.normal.dot(rays[k].direction);
    // Range along sub-ray k to the central hit's plane (the plane through o + d_c t_c with normal n).
    const bool on_plane_ray = std::abs(n_dot_k) > 1e-4f;
    const float expected = on_plane_ray ? central.distance * n_dot_c / n_dot_k : central.distance;
    if (!(std::abs(h.distance - expected) <= c.straddle_range_m)) return true;
  }
  return false;
}

int edgeRays(const LidarContext& c, const PulseDirection& pulse, std::uint64_t index, LidarScratch& s) {
  // The same sampler construction with more sub-rays; its own spiral rotation from (seed, index).
  const int n_edge = c.edge_sampler.size();
  c.edge_sampler.directions(pulse.direction, c.options.seed, index, s.edge_dirs.data(), s.edge_weights.data());
  for (int j = 0; j < n_edge; ++j) s.edge_rays[static_cast<std::size_t>(j)] = c.ray(s.edge_dirs[static_cast<std::size_t>(j)]);
  return n_edge;
}

int groupStride(const LidarContext& c) { return c.sampler.size() + (c.refine ? kProbes : 0); }

void prepareScratch(const LidarContext& c, LidarScratch& s) {
  if (!s.rays.empty()) return;
  const int n_sub = c.sampler.size(), stride = groupStride(c);
  const Ray blank{Eigen::Vector3f::Zero(), Eigen::Vector3f::UnitX(), 0.0f, 1e30f};
  s.rays.assign(static_cast<std::size_t>(kPacket) * (1 + stride), blank);
  s.hits.resize(s.rays.size());
  s.dirs.resize(static_cast<std::size_t>(n_sub));
  s.weights.resize(static_cast<std::size_t>(n_sub));
  const auto n_edge = static_cast<std::size_t>(c.refine ? c.edge_sampler.size() : 0);
  s.edge_rays.assign(n_edge, blank);
  s.edge_hits.resize(n_edge);
  s.edge_dirs.resize(n_edge);
  s.edge_weights.resize(n_edge);
  s.edge_x.resize(n_edge);
  const std::size_t most = std::max(static_cast<std::size_t>(n_sub), n_edge);
  s.rho.resize(most);
  s.retro = std::make_unique<bool[]>(most);
  s.returns.reserve(most);
  if (c.local) {
    s.edge_which.resize(n_edge);
    s.cell_mixed.resize(static_cast<std::size_t>(n_sub));
  }
}

int groupPulses(const LidarContext& c, std::uint64_t first, std::uint64_t last, PulseDirection* pulses,
                std::uint64_t* indices, std::uint64_t* blocked) {
  int n = 0;
  for (std::uint64_t i = first; i < last; ++i) {
    const PulseDirection p = c.pattern.pulse(i);
    if (!p.valid) {
      ++*blocked;
      continue;
    }
    pulses[n] = p;
    indices[n] = i;
    ++n;
  }
  return n;
}

std::size_t groupRays(const LidarContext& c, const PulseDirection* pulses, const std::uint64_t* indices, int n,
                      LidarScratch& s) {
  const int n_sub = c.sampler.size(), stride = groupStride(c);
  // With refinement, each pulse also traces kProbes rays on the footprint's clip ellipse (tail_sigmas,
  // offsets c.probe_tan_v/h), for the straddle test only: a pulse whose tail barely reaches an edge
  // (all 32 sub-rays in the sky, the lid's last percent of energy beyond the outermost sub-ray at
  // 2.7 sigma) is found too.
  const int n_probe = stride - n_sub;
  for (int k = 0; k < n; ++k) s.rays[static_cast<std::size_t>(k)] = c.ray(pulses[k].direction);
  for (int k = 0; k < n; ++k) {
    c.sampler.directions(pulses[k].direction, c.options.seed, indices[k], s.dirs.data(), s.weights.data());
    Ray* sub = s.rays.data() + n + static_cast<std::size_t>(k) * stride;
    for (int j = 0; j < n_sub; ++j) sub[j] = c.ray(s.dirs[static_cast<std::size_t>(j)]);
    if (n_probe > 0) {
      Eigen::Vector3d v, h;
      c.sampler.axes(pulses[k].direction, &v, &h);
      for (int j = 0; j < n_probe; ++j) {
        const Eigen::Vector3d u = pulses[k].direction + c.probe_tan_v[j] * v + c.probe_tan_h[j] * h;
        sub[n_sub + j] = c.ray(u.normalized());
      }
    }
  }
  return static_cast<std::size_t>(n) * (1 + stride);
}

void runTask(const LidarContext& c, std::uint64_t begin, std::uint64_t end, LidarScratch& s, TaskOutput& out) {
  StageClock clock(c.options.time_stages);
  const int n_sub = c.sampler.size(), stride = groupStride(c);
  prepareScratch(c, s);
  PulseDirection pulses[kPacket];
  std::uint64_t indices[kPacket];
  for (std::uint64_t first = begin; first < end; first += kPacket) {
    const std::uint64_t last = std::min<std::uint64_t>(first + kPacket, end);
    const int n = groupPulses(c, first, last, pulses, indices, &out.blocked);
    clock.lap(&s.nanos.pattern);
    if (n == 0) continue;
    const std::size_t count = groupRays(c, pulses, indices, n, s);
    clock.lap(&s.nanos.beam);
    c.caster.intersect(s.rays.data(), s.hits.data(), count);
    clock.lap(&s.nanos.trace);
    out.rays += count;
    for (int k = 0; k < n; ++k) {
      const std::size_t base = n + static_cast<std::size_t>(k) * stride;
      const Hit& central = s.hits[static_cast<std::size_t>(k)];
      if (c.refine && straddlesEdge(c, s.rays[static_cast<std::size_t>(k)], central, s.rays.data() + base,
                                    s.hits.data() + base, stride)) {
        clock.lap(&s.nanos.echo);
        if (c.local) {
          refinePulseLocal(c, pulses[k], indices[k], s.rays[static_cast<std::size_t>(k)], central,
                           s.rays.data() + base, s.hits.data() + base, clock, s, out);
          emitPoints(c, indices[k], pulses[k], central, s, out);
          continue;
        }
        if (c.adaptive) {
          refinePulse(c, pulses[k], indices[k], central, s.hits.data() + base, stride, clock, s, out);
          emitPoints(c, indices[k], pulses[k], central, s, out);
          continue;
        }
        const int n_edge = edgeRays(c, pulses[k], indices[k], s);
        clock.lap(&s.nanos.beam);
        c.caster.intersect(s.edge_rays.data(), s.edge_hits.data(), static_cast<std::size_t>(n_edge));
        clock.lap(&s.nanos.trace);
        out.rays += static_cast<std::uint64_t>(n_edge);
        out.edge_rays += static_cast<std::uint64_t>(n_edge);
        ++out.refined;
        processPulse(c, indices[k], pulses[k], central, s.edge_rays.data(), s.edge_hits.data(), s.edge_weights.data(),
                     n_edge, s, out);
        continue;
      }
      processPulse(c, indices[k], pulses[k], central, s.rays.data() + base, s.hits.data() + base, s.weights.data(),
                   n_sub, s, out);
    }
    clock.lap(&s.nanos.echo);
  }
}

}  // namespace mfcalib::sim::detail
