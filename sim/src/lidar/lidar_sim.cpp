// The LiDAR simulator (lidar_sim.hpp): pulses -> sub-rays -> waveform echoes -> labelled points.
#include "mfcalib/sim/lidar_sim.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <Eigen/Geometry>
#include <cmath>
#include <limits>
#include <mutex>
#include <vector>

#include "mfcalib/core/error.hpp"
#include "mfcalib/sim/beam.hpp"
#include "mfcalib/sim/random.hpp"

namespace mfcalib::sim {
namespace {

constexpr int kPacket = 16;  // pulses whose central rays share one packet
constexpr int kProbes = 8;  // edge refinement's probe rays per pulse, on the footprint's clip ellipse

struct PointRecord {
  Eigen::Vector3f p, p0, ps;
  float intensity;
  double time;
  std::uint32_t object;
  std::uint8_t label, echoes, return_index, channel;
};

struct TaskOutput {
  std::vector<PointRecord> points;
  std::uint64_t blocked = 0, no_echo = 0, multi_echo = 0, rays = 0, refined = 0;
};

/// Everything a worker needs, fixed for the run.
struct Context {
  const RayCaster& caster;
  const LidarModel& model;
  const ScanPattern& pattern;
  const LidarSimOptions& options;
  BeamSampler sampler;
  BeamSampler edge_sampler;  // edge_sub_rays of them (unused when refinement is off)
  bool refine = false;
  EchoOptions echo;
  Eigen::Matrix3f R_world_lidar;
  Eigen::Vector3f origin;
  double range_sigma = 0.0;
  double beam_sigma_max = 0.0;
  double sigma_v = 0.0, sigma_h = 0.0;  // footprint 1-sigma angles (radians)
  double straddle_range_m = 0.0;        // a sub-ray hit farther off the central hit's plane: it straddles an edge
  float tfar = 0.0f;
  /// A ray from the LiDAR along LiDAR-frame direction d.
  Ray ray(const Eigen::Vector3d& d) const {
    return Ray{origin, R_world_lidar * d.cast<float>(), 0.0f, tfar};
  }
};

/// Scratch buffers reused across the packets of one task.
struct Scratch {
  std::vector<Ray> rays;
  std::vector<Hit> hits;
  std::vector<Eigen::Vector3d> dirs;
  std::vector<double> weights;
  std::vector<Ray> edge_rays;  // one pulse's refinement
  std::vector<Hit> edge_hits;
  std::vector<Eigen::Vector3d> edge_dirs;
  std::vector<double> edge_weights;
  std::vector<SubRayReturn> returns;
  std::vector<Echo> echoes;
  std::vector<int> selected;
};

int labelFor(const Context& c, double echo_range, const Hit& central, const Eigen::Vector3f& central_dir,
             const std::vector<SubRayReturn>& returns) {
  const double tol = c.options.label_tolerance_m;
  double rc = std::numeric_limits<double>::infinity();
  if (central.hit) {
    rc = central.distance;
    const double cos_i = std::clamp(static_cast<double>(std::abs(central.normal.dot(central_dir))), 1e-3, 1.0);
    const double tan_i = std::min(std::sqrt(1.0 - cos_i * cos_i) / cos_i, 10.0);
    const double tol_c = tol + 3.0 * rc * c.beam_sigma_max * tan_i;
    if (std::abs(echo_range - rc) <= tol_c) return kLabelTrue;
  }
  // The nearest sub-ray hit in range decides which surface the echo belongs to.
  double best = std::numeric_limits<double>::infinity(), best_range = 0.0;
  for (const SubRayReturn& r : returns) {
    const double d = std::abs(r.range - echo_range);
    if (d < best) {
      best = d;
      best_range = r.range;
    }
  }
  if (!(best <= tol)) return kLabelBleeding;
  return best_range < rc ? kLabelInflation : kLabelErosion;
}

/// Do the sub-rays (or probes) straddle an edge: some hit and some miss, more than one object, or a
/// hit off the plane of the central ray's hit by more than the pulse's range resolution
/// (straddle_range_m: 3 range sigmas, 0.76 m for the Avia)? The plane, not the central range, is the
/// reference because a surface seen at grazing incidence (the ground 20 m out) spreads its sub-rays
/// over metres of range without any edge in the footprint; a crease (a crate's front face and lid,
/// one object) leaves the plane.
bool straddlesEdge(const Context& c, const Ray& central_ray, const Hit& central, const Ray* rays, const Hit* hits,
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

void processPulse(const Context& c, std::uint64_t index, const PulseDirection& pulse, const Hit& central,
                  const Ray* sub_rays, const Hit* sub_hits, const double* weights, int n_sub, Scratch& s,
                  TaskOutput& out) {
  s.returns.clear();
  for (int k = 0; k < n_sub; ++k) {
    const Hit& h = sub_hits[k];
    if (!h.hit || !(h.distance > 0.0f)) continue;
    bool retro = false;
    const double rho = c.caster.reflectivity(h, &retro);
    const double r = h.distance;
    const double cos_i = std::abs(h.normal.dot(sub_rays[k].direction));
    // Equal-weight sampling (beam.hpp): every pulse has the same weights, 1 / N.
    const double e = weights[k] * (retro ? rho * c.options.retro_gain : rho * cos_i) / (r * r);
    if (e > 0.0) s.returns.push_back({r, e, h.object_id, k});
  }
  detectEchoes(s.returns, c.echo, &s.echoes);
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
    PointRecord p;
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

/// Pulses [begin, end): packets of 16 pulses, central rays first, then each pulse's sub-rays.
void runTask(const Context& c, std::uint64_t begin, std::uint64_t end, TaskOutput& out) {
  Scratch s;
  const int n_sub = c.sampler.size();
  // With refinement, each pulse also traces kProbes rays on the footprint's clip ellipse (tail_sigmas),
  // for the straddle test only: a pulse whose tail barely reaches an edge (all 32 sub-rays in the sky,
  // the lid's last percent of energy beyond the outermost sub-ray at 2.7 sigma) is found too.
  const double probe_sigmas = c.model.beam.tail_sigmas;
  const int n_probe = c.refine ? kProbes : 0, stride = n_sub + n_probe;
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
  PulseDirection pulses[kPacket];
  std::uint64_t indices[kPacket];
  for (std::uint64_t first = begin; first < end; first += kPacket) {
    const std::uint64_t last = std::min<std::uint64_t>(first + kPacket, end);
    int n = 0;
    for (std::uint64_t i = first; i < last; ++i) {
      const PulseDirection p = c.pattern.pulse(i);
      if (!p.valid) {
        ++out.blocked;
        continue;
      }
      pulses[n] = p;
      indices[n] = i;
      ++n;
    }
    if (n == 0) continue;
    for (int k = 0; k < n; ++k) s.rays[static_cast<std::size_t>(k)] = c.ray(pulses[k].direction);
    for (int k = 0; k < n; ++k) {
      c.sampler.directions(pulses[k].direction, c.options.seed, indices[k], s.dirs.data(), s.weights.data());
      Ray* sub = s.rays.data() + n + static_cast<std::size_t>(k) * stride;
      for (int j = 0; j < n_sub; ++j) sub[j] = c.ray(s.dirs[static_cast<std::size_t>(j)]);
      if (n_probe > 0) {
        Eigen::Vector3d v, h;
        c.sampler.axes(pulses[k].direction, &v, &h);
        for (int j = 0; j < n_probe; ++j) {
          const double phi = 2.0 * M_PI * j / n_probe;
          const Eigen::Vector3d u = pulses[k].direction + std::tan(probe_sigmas * c.sigma_v * std::cos(phi)) * v +
                                    std::tan(probe_sigmas * c.sigma_h * std::sin(phi)) * h;
          sub[n_sub + j] = c.ray(u.normalized());
        }
      }
    }
    const std::size_t count = static_cast<std::size_t>(n) * (1 + stride);
    c.caster.intersect(s.rays.data(), s.hits.data(), count);
    out.rays += count;
    for (int k = 0; k < n; ++k) {
      const std::size_t base = n + static_cast<std::size_t>(k) * stride;
      const Hit& central = s.hits[static_cast<std::size_t>(k)];
      if (c.refine && straddlesEdge(c, s.rays[static_cast<std::size_t>(k)], central, s.rays.data() + base,
                                    s.hits.data() + base, stride)) {
        // The same sampler construction with more sub-rays; its own spiral rotation from (seed, index).
        const int n_edge = c.edge_sampler.size();
        c.edge_sampler.directions(pulses[k].direction, c.options.seed, indices[k], s.edge_dirs.data(),
                                  s.edge_weights.data());
        for (int j = 0; j < n_edge; ++j)
          s.edge_rays[static_cast<std::size_t>(j)] = c.ray(s.edge_dirs[static_cast<std::size_t>(j)]);
        c.caster.intersect(s.edge_rays.data(), s.edge_hits.data(), static_cast<std::size_t>(n_edge));
        out.rays += static_cast<std::uint64_t>(n_edge);
        ++out.refined;
        processPulse(c, indices[k], pulses[k], central, s.edge_rays.data(), s.edge_hits.data(), s.edge_weights.data(),
                     n_edge, s, out);
        continue;
      }
      processPulse(c, indices[k], pulses[k], central, s.rays.data() + base, s.hits.data() + base, s.weights.data(),
                   n_sub, s, out);
    }
  }
}

}  // namespace

std::string pointLabelName(int label) {
  switch (label) {
    case kLabelTrue: return "true";
    case kLabelInflation: return "inflation";
    case kLabelBleeding: return "bleeding";
    case kLabelErosion: return "erosion";
  }
  return "unknown";
}

void LidarSimOptions::check() const {
  if (!(integration_time_s >= 0.0) || !std::isfinite(integration_time_s))
    throw Error("lidar: integration_time_s must be finite and >= 0");
  if (sub_rays < 1 || sub_rays > 4096) throw Error("lidar: sub_rays must be in [1, 4096]");
  if (edge_sub_rays < 0 || edge_sub_rays > 4096) throw Error("lidar: edge_sub_rays must be in [0, 4096]");
  if (!(edge_rim_share >= 0.0 && edge_rim_share <= 0.9)) throw Error("lidar: edge_rim_share must be in [0, 0.9]");
  if (!std::isfinite(range_sigma_m)) throw Error("lidar: range_sigma_m must be finite");
  if (!(retro_gain >= 1.0)) throw Error("lidar: retro_gain must be >= 1");
  if (!(label_tolerance_m > 0.0)) throw Error("lidar: label_tolerance_m must be positive");
  if (pulses_per_task < kPacket || pulses_per_task % kPacket != 0)
    throw Error("lidar: pulses_per_task must be a positive multiple of 16");
  if (detection_threshold == 0.0 || !std::isfinite(detection_threshold))
    throw Error("lidar: detection_threshold must be positive (or negative for the model's)");
  if (pulse_width_ns == 0.0 || !std::isfinite(pulse_width_ns))
    throw Error("lidar: pulse_width_ns must be positive (or negative for the model's)");
}

LidarSimResult simulateLidar(const RayCaster& caster, const LidarModel& model, const ScanPattern& pattern,
                             const Isometry3d& T_world_lidar, const LidarSimOptions& options) {
  options.check();
  model.check();
  const auto t0 = std::chrono::steady_clock::now();
  BeamSamplingOptions bo;
  bo.sub_rays = options.sub_rays;
  bo.rotate_per_pulse = options.rotate_beam_per_pulse;
  BeamSamplingOptions edge_bo = bo;
  // A thin beam (sub_rays = 1) has no footprint to refine, and sub_rays >= edge_sub_rays needs none.
  const bool refine = options.sub_rays > 1 && options.edge_sub_rays > options.sub_rays;
  edge_bo.sub_rays = refine ? options.edge_sub_rays : 1;
  edge_bo.rim_share = refine ? options.edge_rim_share : 0.0;
  Context c{caster, model, pattern, options, BeamSampler(model.beam, bo), BeamSampler(model.beam, edge_bo), refine,
            EchoOptions{}, T_world_lidar.rotation().cast<float>(), T_world_lidar.translation().cast<float>()};
  c.echo.pulse_width_ns = options.pulse_width_ns > 0.0 ? options.pulse_width_ns : model.pulse_width_ns;
  c.echo.detection_threshold = options.detection_threshold > 0.0
                                   ? options.detection_threshold
                                   : 0.1 / (model.detection_range_10pct_m * model.detection_range_10pct_m);
  c.echo.check();
  c.straddle_range_m = 3.0 * c.echo.rangeSigmaM();
  c.tfar = static_cast<float>(model.max_range_m * 1.05);
  c.range_sigma = options.range_sigma_m >= 0.0 ? options.range_sigma_m : model.range_sigma_m;
  c.beam_sigma_max = std::max(model.beam.sigmaVerticalRad(), model.beam.sigmaHorizontalRad());
  c.sigma_v = model.beam.sigmaVerticalRad();
  c.sigma_h = model.beam.sigmaHorizontalRad();

  LidarSimResult result;
  result.detection_threshold = c.echo.detection_threshold;
  result.range_sigma_m = c.range_sigma;
  result.pulses = pattern.pulseCount(options.integration_time_s);
  const std::uint64_t per_task = static_cast<std::uint64_t>(options.pulses_per_task);
  const std::size_t tasks = static_cast<std::size_t>((result.pulses + per_task - 1) / per_task);
  std::vector<TaskOutput> outputs(tasks);
  std::atomic<std::uint64_t> done{0};
  std::mutex progress_mutex;

  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, tasks, 1), [&](const tbb::blocked_range<std::size_t>& r) {
    for (std::size_t t = r.begin(); t != r.end(); ++t) {
      const std::uint64_t b = options.first_pulse + t * per_task;
      const std::uint64_t e = options.first_pulse + std::min<std::uint64_t>((t + 1) * per_task, result.pulses);
      outputs[t].points.reserve(static_cast<std::size_t>(e - b));
      runTask(c, b, e, outputs[t]);
      const std::uint64_t now = done += e - b;
      if (options.progress) {
        std::unique_lock<std::mutex> lock(progress_mutex, std::try_to_lock);
        if (lock.owns_lock()) options.progress(static_cast<double>(now) / static_cast<double>(result.pulses));
      }
    }
  });

  // Concatenate in pulse order (deterministic), converting to the cloud's columns.
  std::vector<std::size_t> offset(tasks + 1, 0);
  for (std::size_t t = 0; t < tasks; ++t) {
    offset[t + 1] = offset[t] + outputs[t].points.size();
    result.pulses_blocked += outputs[t].blocked;
    result.pulses_no_echo += outputs[t].no_echo;
    result.pulses_multi_echo += outputs[t].multi_echo;
    result.rays_traced += outputs[t].rays;
    result.pulses_refined += outputs[t].refined;
  }
  PointCloud& cloud = result.cloud;
  const std::size_t n = offset[tasks];
  cloud.points.resize(n);
  cloud.intensity.resize(n);
  const char* names[] = {"label", "x0", "y0", "z0", "xs", "ys", "zs", "object", "echoes", "return_index", "channel", "time"};
  const FieldType types[] = {FieldType::kU8,  FieldType::kF32, FieldType::kF32, FieldType::kF32,
                             FieldType::kF32, FieldType::kF32, FieldType::kF32, FieldType::kU32,
                             FieldType::kU8,  FieldType::kU8,  FieldType::kU8,  FieldType::kF64};
  std::vector<double*> col;
  for (std::size_t f = 0; f < 12; ++f) cloud.addField(names[f], types[f]);
  for (std::size_t f = 0; f < 12; ++f) col.push_back(cloud.field(names[f])->values.data());
  tbb::parallel_for(std::size_t{0}, tasks, [&](std::size_t t) {
    std::size_t i = offset[t];
    for (const PointRecord& p : outputs[t].points) {
      cloud.points[i] = p.p;
      cloud.intensity[i] = p.intensity;
      const double v[12] = {double(p.label), p.p0.x(), p.p0.y(), p.p0.z(), p.ps.x(), p.ps.y(), p.ps.z(),
                            double(p.object), double(p.echoes), double(p.return_index), double(p.channel), p.time};
      for (std::size_t f = 0; f < 12; ++f) col[f][i] = v[f];
      ++i;
    }
    std::vector<PointRecord>().swap(outputs[t].points);
  });
  for (std::size_t i = 0; i < n; ++i) ++result.label_counts[static_cast<std::size_t>(col[0][i])];

  result.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  result.threads = tbb::this_task_arena::max_concurrency();
  if (result.wall_s > 0.0) {
    result.rays_per_second = static_cast<double>(result.rays_traced) / result.wall_s;
    result.pulses_per_second = static_cast<double>(result.pulses) / result.wall_s;
  }
  if (options.progress) options.progress(1.0);
  return result;
}

}  // namespace mfcalib::sim
