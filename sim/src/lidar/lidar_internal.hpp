#pragma once
// Private to the LiDAR simulator (lidar_sim.hpp): what a worker needs for a run, its reusable
// scratch, and one task (a block of consecutive pulses) from the pattern to the points.
#include <Eigen/Core>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <memory>
#include <vector>

#include "lidar/edge_cells.hpp"
#include "lidar/edge_schedule.hpp"
#include "mfcalib/sim/beam.hpp"
#include "mfcalib/sim/echo.hpp"
#include "mfcalib/sim/lidar_sim.hpp"

namespace mfcalib::sim::detail {

constexpr int kPacket = 16;  // pulses whose central rays share one packet
constexpr int kProbes = 8;   // edge refinement's probe rays per pulse, on the footprint's clip ellipse

/// Everything a worker needs, fixed for the run.
struct LidarContext {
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
  /// tan of the probes' offsets along the vertical and horizontal axes (the same for every pulse:
  /// the probes sit at fixed angles on the clip ellipse), set when refinement is on.
  double probe_tan_v[kProbes] = {}, probe_tan_h[kProbes] = {};
  /// The edge sub-rays' progressive order and checkpoints, and the settling tolerances (adaptive:
  /// refinement stops when settled; edge_settle_tolerance > 0).
  EdgeSchedule edge_schedule{};
  bool adaptive = false;
  double settle_range_m = 0.0, settle_amplitude = 0.0;
  /// Local refinement (edge_refinement kLocal): the first pass's cells over the edge sub-rays, and
  /// the probes' unit offsets on the clip ellipse (footprint sigmas, vertical and horizontal).
  bool local = false;
  EdgeCells edge_cells{};
  double probe_unit_v[kProbes] = {}, probe_unit_h[kProbes] = {};
  /// A ray from the LiDAR along LiDAR-frame direction d.
  Ray ray(const Eigen::Vector3d& d) const { return Ray{origin, R_world_lidar * d.cast<float>(), 0.0f, tfar}; }
};

/// tan(incidence) from |cos(incidence)|, capped at 10 (84 deg): how far a footprint's ranges spread
/// on a tilted surface per unit of its angular size (the labels' allowances).
inline double footprintTan(double cos_incidence) {
  const double c = std::clamp(cos_incidence, 1e-3, 1.0);
  return std::min(std::sqrt(1.0 - c * c) / c, 10.0);
}

/// Thread-seconds per stage, as nanoseconds (summed per worker, then over workers).
struct StageNanos {
  std::int64_t pattern = 0, beam = 0, trace = 0, echo = 0;
};

/// A stopwatch that charges the time since the last lap to a stage; free when timing is off.
class StageClock {
 public:
  using Clock = std::chrono::steady_clock;
  explicit StageClock(bool on) : on_(on) {
    if (on_) last_ = Clock::now();
  }
  void lap(std::int64_t* stage) {
    if (!on_) return;
    const Clock::time_point now = Clock::now();
    *stage += std::chrono::duration_cast<std::chrono::nanoseconds>(now - last_).count();
    last_ = now;
  }

 private:
  bool on_;
  Clock::time_point last_;
};

/// Buffers reused by every task a thread runs (sized once, never per pulse).
struct LidarScratch {
  std::vector<Ray> rays;
  std::vector<Hit> hits;
  std::vector<Eigen::Vector3d> dirs;
  std::vector<double> weights;
  std::vector<Ray> edge_rays;  // one pulse's refinement
  std::vector<Hit> edge_hits;
  std::vector<Eigen::Vector3d> edge_dirs;
  std::vector<double> edge_weights;
  std::vector<double> edge_x;         // per edge slot: reflectivity x cos(incidence) (or x retro_gain)
  std::vector<int> edge_which;        // local refinement: the edge sampler indices traced
  std::vector<char> cell_mixed;       // local refinement: which first-pass cells are traced again
  std::vector<Echo> prev_echoes;      // the previous checkpoint's echoes
  std::vector<float> rho;             // one pulse's reflectivities, per sub-ray
  std::unique_ptr<bool[]> retro;      // and whether each is retroreflective
  std::vector<SubRayReturn> returns;
  std::vector<Echo> echoes;
  std::vector<int> selected, prev_selected;
  StageNanos nanos;
};

/// The points and counts of one task.
struct TaskOutput {
  std::vector<LidarPoint> points;
  std::uint64_t pulses = 0, blocked = 0, no_echo = 0, multi_echo = 0, rays = 0, refined = 0, settled = 0;
  std::uint64_t edge_rays = 0;  // edge sub-rays traced (of `rays`)
  void clear() {
    points.clear();
    pulses = blocked = no_echo = multi_echo = rays = refined = settled = edge_rays = 0;
  }
};

/// The run's context for these options (the samplers, the echo's options, the thresholds).
LidarContext makeLidarContext(const RayCaster& caster, const LidarModel& model, const ScanPattern& pattern,
                              const Isometry3d& T_world_lidar, const LidarSimOptions& options);

/// Rays per pulse after the central ray: the sub-rays, then the probes when refinement is on.
int groupStride(const LidarContext& c);
/// Sizes the scratch's buffers for this context (once per thread).
void prepareScratch(const LidarContext& c, LidarScratch& s);
/// The valid pulses of [first, last) (at most 16) into pulses / indices; counts the blocked ones.
int groupPulses(const LidarContext& c, std::uint64_t first, std::uint64_t last, PulseDirection* pulses,
                std::uint64_t* indices, std::uint64_t* blocked);
/// The rays of n pulses in the simulator's layout into s.rays: the n central rays, then each
/// pulse's groupStride() rays. Returns how many.
std::size_t groupRays(const LidarContext& c, const PulseDirection* pulses, const std::uint64_t* indices, int n,
                      LidarScratch& s);

/// Does the footprint of the pulse whose central ray and hit these are straddle an edge, judged on
/// its n sub-rays (and probes) and their hits? Such a pulse is traced again with the edge sampler.
bool straddlesEdge(const LidarContext& c, const Ray& central_ray, const Hit& central, const Ray* rays, const Hit* hits,
                   int n);
/// The refinement's rays of one pulse into s.edge_rays (directions and weights into s.edge_dirs,
/// s.edge_weights). Returns how many.
int edgeRays(const LidarContext& c, const PulseDirection& pulse, std::uint64_t index, LidarScratch& s);

/// The points of a pulse from its echoes in s.echoes and its returns in s.returns (the labels').
void emitPoints(const LidarContext& c, std::uint64_t index, const PulseDirection& pulse, const Hit& central,
                LidarScratch& s, TaskOutput& out);
/// Edge refinement of one pulse whose first pass (central ray, then n_first sub-rays and probes)
/// straddles an edge: traces its edge sub-rays checkpoint by checkpoint until its echoes are
/// settled (or all of them), leaving the echoes in s.echoes and their returns in s.returns.
void refinePulse(const LidarContext& c, const PulseDirection& pulse, std::uint64_t index, const Hit& central,
                 const Hit* first_hits, int n_first, StageClock& clock, LidarScratch& s, TaskOutput& out);

/// Local refinement's choice for a pulse whose first pass straddles an edge: the cells where it
/// disagrees into s.cell_mixed and their edge sub-rays (sampler indices, cell after cell) into
/// s.edge_which. Returns how many.
int localEdgeSelection(const LidarContext& c, std::uint64_t index, const Ray& central_ray, const Hit& central,
                       const Ray* first_rays, const Hit* first_hits, LidarScratch& s);
/// The rays of the first m of s.edge_which into s.edge_rays.
void localEdgeRays(const LidarContext& c, const PulseDirection& pulse, std::uint64_t index, int m, LidarScratch& s);
/// Local edge refinement of one pulse whose first pass straddles an edge (edge_cells.hpp): traces
/// the edge sub-rays of the cells where its first pass (first_rays / first_hits: the sub-rays,
/// then the probes) disagrees, leaving the echoes in s.echoes and their returns in s.returns.
void refinePulseLocal(const LidarContext& c, const PulseDirection& pulse, std::uint64_t index, const Ray& central_ray,
                      const Hit& central, const Ray* first_rays, const Hit* first_hits, StageClock& clock,
                      LidarScratch& s, TaskOutput& out);

/// Pulses [begin, end): packets of 16 pulses, central rays first, then each pulse's sub-rays.
void runTask(const LidarContext& c, std::uint64_t begin, std::uint64_t end, LidarScratch& s, TaskOutput& out);

}  // namespace mfcalib::sim::detail
