// The LiDAR simulator (lidar_sim.hpp): the run's set-up, and a TBB pipeline over tasks of
// consecutive pulses whose last stage hands their points to the sink in pulse order.
#include "mfcalib/sim/lidar_sim.hpp"

#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_pipeline.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>
#include <mutex>
#include <vector>

#include "lidar/lidar_internal.hpp"
#include "mfcalib/core/error.hpp"
#include "mfcalib/sim/lidar_sink.hpp"

namespace mfcalib::sim {

using detail::kPacket;

std::string pointLabelName(int label) {
  switch (label) {
    case kLabelTrue: return "true";
    case kLabelInflation: return "inflation";
    case kLabelBleeding: return "bleeding";
    case kLabelErosion: return "erosion";
  }
  return "unknown";
}

std::string edgeRefinementName(EdgeRefinement r) { return r == EdgeRefinement::kLocal ? "local" : "full"; }

EdgeRefinement parseEdgeRefinement(const std::string& name) {
  if (name == "local") return EdgeRefinement::kLocal;
  if (name == "full") return EdgeRefinement::kFull;
  throw Error("lidar: edge refinement must be local or full, not '" + name + "'");
}

void LidarSimOptions::check() const {
  if (!(integration_time_s >= 0.0) || !std::isfinite(integration_time_s))
    throw Error("lidar: integration_time_s must be finite and >= 0");
  if (sub_rays < 1 || sub_rays > 4096) throw Error("lidar: sub_rays must be in [1, 4096]");
  if (edge_sub_rays < 0 || edge_sub_rays > 4096) throw Error("lidar: edge_sub_rays must be in [0, 4096]");
  if (!(edge_rim_share >= 0.0 && edge_rim_share <= 0.9)) throw Error("lidar: edge_rim_share must be in [0, 0.9]");
  if (!(edge_settle_tolerance >= 0.0 && edge_settle_tolerance <= 1.0))
    throw Error("lidar: edge_settle_tolerance must be in [0, 1]");
  if (edge_settle_tolerance > 0.0 && edge_refinement != EdgeRefinement::kFull)
    throw Error("lidar: edge_settle_tolerance applies to the full edge refinement only (--edge-refinement full)");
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

namespace {

/// Task outputs in flight, reused: their point buffers are touched once, not once per task (fresh
/// memory costs a page fault per 4 KB, more than filling it).
class OutputPool {
 public:
  detail::TaskOutput* acquire() {
    std::lock_guard<std::mutex> lock(mutex_);
    if (free_.empty()) {
      all_.push_back(std::make_unique<detail::TaskOutput>());
      return all_.back().get();
    }
    detail::TaskOutput* out = free_.back();
    free_.pop_back();
    return out;
  }
  void release(detail::TaskOutput* out) {
    std::lock_guard<std::mutex> lock(mutex_);
    free_.push_back(out);
  }

 private:
  std::mutex mutex_;
  std::vector<std::unique_ptr<detail::TaskOutput>> all_;
  std::vector<detail::TaskOutput*> free_;
};

double seconds(std::int64_t ns) { return 1e-9 * static_cast<double>(ns); }

}  // namespace

namespace detail {

LidarContext makeLidarContext(const RayCaster& caster, const LidarModel& model, const ScanPattern& pattern,
                              const Isometry3d& T_world_lidar, const LidarSimOptions& options) {
  BeamSamplingOptions bo;
  bo.sub_rays = options.sub_rays;
  bo.rotate_per_pulse = options.rotate_beam_per_pulse;
  BeamSamplingOptions edge_bo = bo;
  // A thin beam (sub_rays = 1) has no footprint to refine, and sub_rays >= edge_sub_rays needs none.
  const bool refine = options.sub_rays > 1 && options.edge_sub_rays > options.sub_rays;
  edge_bo.sub_rays = refine ? options.edge_sub_rays : 1;
  edge_bo.rim_share = refine ? options.edge_rim_share : 0.0;
  LidarContext c{caster,   model,         pattern,
                         options,  BeamSampler(model.beam, bo), BeamSampler(model.beam, edge_bo),
                         refine,   EchoOptions{}, T_world_lidar.rotation().cast<float>(),
                         T_world_lidar.translation().cast<float>()};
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
  if (refine) {
    c.edge_schedule = detail::EdgeSchedule(c.edge_sampler);
    c.adaptive = options.edge_settle_tolerance > 0.0 && c.edge_schedule.checkpoints() > 1;
    c.settle_range_m = options.edge_settle_tolerance * c.echo.rangeSigmaM();
    c.settle_amplitude = options.edge_settle_tolerance;
    const double probe_sigmas = model.beam.tail_sigmas;
    for (int j = 0; j < kProbes; ++j) {
      const double phi = 2.0 * M_PI * j / kProbes;
      c.probe_tan_v[j] = std::tan(probe_sigmas * c.sigma_v * std::cos(phi));
      c.probe_tan_h[j] = std::tan(probe_sigmas * c.sigma_h * std::sin(phi));
      c.probe_unit_v[j] = probe_sigmas * std::cos(phi);
      c.probe_unit_h[j] = probe_sigmas * std::sin(phi);
    }
    c.local = options.edge_refinement == EdgeRefinement::kLocal;
    if (c.local) c.edge_cells = detail::EdgeCells(c.sampler, c.edge_sampler);
  }
  return c;
}

}  // namespace detail

LidarSimResult simulateLidar(const RayCaster& caster, const LidarModel& model, const ScanPattern& pattern,
                             const Isometry3d& T_world_lidar, const LidarSimOptions& options, LidarPointSink* sink) {
  options.check();
  model.check();
  const auto t0 = std::chrono::steady_clock::now();
  const detail::LidarContext c = detail::makeLidarContext(caster, model, pattern, T_world_lidar, options);

  LidarSimResult result;
  result.detection_threshold = c.echo.detection_threshold;
  result.range_sigma_m = c.range_sigma;
  result.pulses = pattern.pulseCount(options.integration_time_s);
  const std::uint64_t per_task = static_cast<std::uint64_t>(options.pulses_per_task);
  const std::uint64_t tasks = (result.pulses + per_task - 1) / per_task;

  CloudSink cloud_sink;
  LidarPointSink& out = sink != nullptr ? *sink : cloud_sink;
  OutputPool pool;
  tbb::enumerable_thread_specific<detail::LidarScratch> scratch;
  std::int64_t write_ns = 0;
  std::uint64_t next = 0, done = 0;
  // A few tasks per thread in flight: enough to keep every thread busy while one waits its turn
  // to hand its points on, and all the memory the points ever take.
  const std::size_t tokens = 2 * static_cast<std::size_t>(tbb::this_task_arena::max_concurrency()) + 2;
  tbb::parallel_pipeline(
      tokens,
      tbb::make_filter<void, std::uint64_t>(tbb::filter_mode::serial_in_order,
                                            [&](tbb::flow_control& fc) -> std::uint64_t {
                                              if (next == tasks) {
                                                fc.stop();
                                                return 0;
                                              }
                                              return next++;
                                            }) &
          tbb::make_filter<std::uint64_t, detail::TaskOutput*>(
              tbb::filter_mode::parallel,
              [&](std::uint64_t t) {
                detail::TaskOutput* o = pool.acquire();
                o->clear();
                const std::uint64_t b = options.first_pulse + t * per_task;
                const std::uint64_t e = options.first_pulse + std::min<std::uint64_t>((t + 1) * per_task, result.pulses);
                o->pulses = e - b;
                o->points.reserve(static_cast<std::size_t>(e - b));
                detail::runTask(c, b, e, scratch.local(), *o);
                return o;
              }) &
          tbb::make_filter<detail::TaskOutput*, void>(tbb::filter_mode::serial_in_order, [&](detail::TaskOutput* o) {
            const auto tw = std::chrono::steady_clock::now();
            out.consume(o->points.data(), o->points.size());
            write_ns += std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now() - tw)
                            .count();
            result.points += o->points.size();
            result.pulses_blocked += o->blocked;
            result.pulses_no_echo += o->no_echo;
            result.pulses_multi_echo += o->multi_echo;
            result.rays_traced += o->rays;
            result.pulses_refined += o->refined;
            result.pulses_refined_settled += o->settled;
            result.edge_rays_traced += o->edge_rays;
            for (const LidarPoint& p : o->points) ++result.label_counts[p.label];
            done += o->pulses;
            pool.release(o);
            if (options.progress && result.pulses > 0)
              options.progress(static_cast<double>(done) / static_cast<double>(result.pulses));
          }));
  if (sink == nullptr) result.cloud = cloud_sink.take();

  detail::StageNanos total;
  for (const detail::LidarScratch& s : scratch) {
    total.pattern += s.nanos.pattern;
    total.beam += s.nanos.beam;
    total.trace += s.nanos.trace;
    total.echo += s.nanos.echo;
  }
  if (options.time_stages) {
    result.stages.pattern = seconds(total.pattern);
    result.stages.beam = seconds(total.beam);
    result.stages.trace = seconds(total.trace);
    result.stages.echo = seconds(total.echo);
    result.stages.write = seconds(write_ns);
  }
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
