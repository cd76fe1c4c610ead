#pragma once
// The LiDAR simulator: scan pattern x divergent beam x waveform echo, traced with TBB over pulses.
//
// Per pulse i (time t = i / rate): the pattern gives the central direction; the beam sampler gives
// N sub-rays around it; the central ray and the sub-rays are traced (16 pulses' central rays form
// one packet, each pulse's sub-rays are consecutive, so Embree gets coherent 16-wide packets); each
// sub-ray's energy is weight x reflectivity x cos(incidence) / range^2 (retroreflectors:
// weight x reflectivity x retro_gain / range^2); the echoes of the waveform are found
// (echo.hpp) and the return mode picks which become points. A point lies on the CENTRAL ray at its
// echo's range, plus Gaussian range noise: that is what makes inflation and bleeding points, nothing
// paints them on.
//
// The footprint is the beam's Gaussian clipped at BeamModel::tail_sigmas (beam.hpp), the same
// footprint the calibrator's inflation model integrates (calib/footprint_tail.hpp).
//
// Edge refinement (edge_sub_rays > sub_rays; 256 by default): a pulse whose N sub-rays, or 8 probe
// rays on the rim of its footprint (the clip ellipse), do not all end on one surface (some hit and
// some miss, more than one object, or a hit off the plane of the central ray's hit by more than the
// pulse's range resolution) is traced again with edge_sub_rays sub-rays, and those make its echo.
// Its footprint straddles an edge, where the echo hangs on the beam's tail, which 32 equal-weight
// sub-rays sample too coarsely: against a sky-backed pole top on open, 32 sub-rays inflate the pole
// 2.13 footprint sigmas, 256 at the edge 2.68 and the calibrator's model predicts 2.72; on open's
// crate, whose silhouette is a dim lid seen at grazing incidence, 1.60, 1.76 and 1.76
// (tools/bench/bench_pulse_sweep, docs/validation.md). Pulses wholly on one surface keep N.
// With edge_settle_tolerance > 0, a refined pulse traces its edge sub-rays in a progressive order
// (edge_schedule.hpp) and forms its echoes at checkpoints of 32, 64, 128, ... sub-rays; it stops at
// the first checkpoint whose echoes agree with the previous checkpoint's within the tolerance,
// unless an echo or a surface is near the detection threshold, the strongest echo is nearly tied
// with another, or a surface its first pass hit has not been hit yet (the echo there hangs on
// sub-rays still to come); otherwise it traces them all, and is then exactly the pulse refined with
// all edge_sub_rays at once.
// Labels (field "label", see docs/simulator.md), with tol = label_tolerance_m:
//   0 true surface  the echo's range is within tol_c of the central ray's hit, tol_c = tol + 3 x the
//                   footprint's range spread on that surface (r sigma_beam tan(incidence));
//   1 inflation     the echo's range matches (within tol) a sub-ray hit nearer than the central ray's
//                   hit, or the central ray hits nothing: the surface is seen beyond its edge;
//   3 erosion       it matches a sub-ray hit farther than the central ray's hit (a brighter
//                   background wins over the central ray's foreground);
//   2 bleeding      it matches no sub-ray hit within tol (a merged echo between surfaces).
//
// Determinism: every random draw comes from RandomStream(seed, pulse index, purpose), and blocks
// of pulses are handed on in pulse order (a TBB pipeline whose last stage is serial and in order),
// so any thread count gives the identical cloud. The points go to a LidarPointSink block by block
// as they are made: a capture streams them to its PCD (lidar_sink.hpp) instead of holding them.
#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <functional>
#include <string>

#include "mfcalib/core/lidar_model.hpp"
#include "mfcalib/core/point_cloud.hpp"
#include "mfcalib/core/se3.hpp"
#include "mfcalib/sim/echo.hpp"
#include "mfcalib/sim/ray_caster.hpp"
#include "mfcalib/sim/scan_pattern.hpp"

namespace mfcalib::sim {

enum PointLabel : int { kLabelTrue = 0, kLabelInflation = 1, kLabelBleeding = 2, kLabelErosion = 3 };
std::string pointLabelName(int label);  ///< "true", "inflation", "bleeding", "erosion"

/// How a pulse across an edge is traced again (see above and docs/simulator.md).
enum class EdgeRefinement {
  kFull,   ///< all edge_sub_rays over the whole footprint
  kLocal,  ///< the edge sub-rays of the first pass's cells an edge may cross (edge_cells.hpp)
};

std::string edgeRefinementName(EdgeRefinement r);     ///< "full", "local"
EdgeRefinement parseEdgeRefinement(const std::string& name);  ///< throws mfcalib::Error

struct LidarSimOptions {
  double integration_time_s = 10.0;   ///< seconds of scanning (pulses = floor(time x rate))
  std::uint64_t first_pulse = 0;      ///< index of the first pulse (continue a capture)
  int sub_rays = 32;                  ///< sub-rays per pulse (1 = ideal thin beam)
  int edge_sub_rays = 256;            ///< at most, for a pulse across an edge (see above); <= sub_rays: none
  double edge_rim_share = 0.5;        ///< of those, on the footprint's rim beyond 2 sigma (beam.hpp's rim_share)
  /// A refined pulse stops tracing edge sub-rays once its echoes are settled (see above): at a
  /// checkpoint (32, 64, 128, ... sub-rays) they agree with the previous one's in count and objects,
  /// ranges within this fraction of the pulse's range sigma (echo.hpp; Avia 0.255 m) and amplitudes
  /// within this fraction of their own (edge_refinement full only). 0 (default): every refined
  /// pulse traces all its edge sub-rays; 0.03 is the setting measured (docs/simulator.md).
  double edge_settle_tolerance = 0.0;
  /// Which edge sub-rays a refined pulse traces (see above): local (default) those of the cells
  /// the edge may cross, full all of them (the reference; edge_settle_tolerance needs it).
  EdgeRefinement edge_refinement = EdgeRefinement::kLocal;
  bool rotate_beam_per_pulse = true;
  ReturnMode return_mode = ReturnMode::kStrongest;
  double range_sigma_m = -1.0;        ///< 1-sigma range noise, metres; < 0: the model's
  std::uint64_t seed = 1;
  double detection_threshold = -1.0;  ///< peak amplitude; < 0: 0.1 / detection_range_10pct_m^2
  double pulse_width_ns = -1.0;       ///< < 0: the model's
  double retro_gain = 20.0;           ///< retroreflector brightness over a perfect diffuser (assumption)
  double label_tolerance_m = 0.02;    ///< range match tolerance for the labels
  int pulses_per_task = 4096;         ///< TBB grain (a multiple of 16)
  /// Called with the fraction done (0..1), from worker threads but never concurrently; may be empty.
  std::function<void(double)> progress;
  bool time_stages = true;            ///< fill LidarSimResult::stages (a clock read per stage and packet)
  void check() const;  ///< throws mfcalib::Error
};

/// One point as the simulator makes it: the cloud's columns (simulateLidar below), LiDAR frame.
struct LidarPoint {
  Eigen::Vector3f p, p0, ps;  ///< the point; its noise-free position; the central ray's hit (NaN: none)
  float intensity = 0.0f;     ///< Livox byte 0..255
  double time = 0.0;          ///< firing time, seconds
  std::uint32_t object = 0;
  std::uint8_t label = 0, echoes = 0, return_index = 0, channel = 0;
};

/// Receives the points block by block in pulse order, from one thread at a time.
class LidarPointSink {
 public:
  virtual ~LidarPointSink() = default;
  virtual void consume(const LidarPoint* points, std::size_t count) = 0;
};

/// Where the LiDAR's time goes, in thread-seconds summed over the workers (on n busy threads they
/// add up to about n x the wall time). write: the sink (the cloud's columns, or the PCD).
struct LidarStageSeconds {
  double pattern = 0.0;  ///< scan pattern: the pulses' directions (Risley refraction)
  double beam = 0.0;     ///< sub-ray and probe directions, the rays' set-up
  double trace = 0.0;    ///< RayCaster::intersect (Embree)
  double echo = 0.0;     ///< returns, waveform echoes, the straddle test, points and labels
  double write = 0.0;    ///< the sink
};

struct LidarSimResult {
  PointCloud cloud;  ///< LiDAR frame; fields below (empty when a sink took the points)
  std::uint64_t points = 0;          ///< emitted (in the cloud or given to the sink)
  std::uint64_t pulses = 0;          ///< fired
  std::uint64_t pulses_blocked = 0;  ///< no light out of the optics (total internal reflection)
  std::uint64_t pulses_no_echo = 0;  ///< nothing detected (sky, too dark, blind zone)
  std::uint64_t pulses_multi_echo = 0;
  std::uint64_t rays_traced = 0;     ///< central rays + sub-rays
  std::uint64_t pulses_refined = 0;  ///< traced again with edge_sub_rays
  std::uint64_t pulses_refined_settled = 0;  ///< of those, settled before tracing all of them
  std::uint64_t edge_rays_traced = 0;  ///< of rays_traced, the refined pulses' edge sub-rays (all of them, settled or local: fewer)
  std::array<std::uint64_t, 4> label_counts{};  ///< by PointLabel
  double detection_threshold = 0.0;  ///< the threshold used
  double range_sigma_m = 0.0;        ///< the noise used
  LidarStageSeconds stages;         ///< when options.time_stages
  double wall_s = 0.0;
  double rays_per_second = 0.0, pulses_per_second = 0.0;
  int threads = 0;
};

/// Simulates `model` scanning through `caster` from pose T_world_lidar along `pattern`.
/// Point fields: intensity (Livox byte 0..255, echo.hpp); "label" u8; "x0","y0","z0" (noise-free
/// point) f32; "xs","ys","zs" (central ray's true surface point, NaN when it hits nothing) f32;
/// "object" u32 (object of the echo); "echoes" u8 (detected echoes of the pulse); "return_index"
/// u8 (0-based among the pulse's reported returns); "channel" u8; "time" f64 (seconds).
/// With a sink, the points go to it (in pulse order) and result.cloud stays empty.
LidarSimResult simulateLidar(const RayCaster& caster, const LidarModel& model, const ScanPattern& pattern,
                             const Isometry3d& T_world_lidar, const LidarSimOptions& options,
                             LidarPointSink* sink = nullptr);

}  // namespace mfcalib::sim
