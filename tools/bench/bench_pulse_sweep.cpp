// How far beyond a silhouette does the simulator keep reporting the foreground, against what the
// calibrator's echo model predicts there? Fires pulses of the simulated LiDAR across one edge of a
// scene, in steps of a fraction of the footprint's sigma along the outward direction, many pulses per
// step (each rotates its sub-ray spiral), and reports per step the fraction of pulses whose reported
// return lies on the foreground. The expected inflation is the integral of that fraction beyond the
// silhouette, E[e] = int_0^inf P(fg | x) dx: what the beam study measures as twice the mean offset
// of the inflation points. It is printed next to calib::predictedInflation given the surfaces the
// pulses at the end of the inflation see (validate::predictAtEdge, as in the beam study), and the reflectivity
// the simulator reports for pulses wholly on and wholly off the foreground.
//
//   bench_pulse_sweep SCENE.glb X Y Z OX OY OZ [pulses_per_step=400] [step_sigmas=0.1] [lidar_model=avia]
//                     [sub_rays=32] [edge_sub_rays=256] [edge_rim_share=0.5]
//                     [edge_refinement=local|full (the simulator's default)]
//
// X Y Z: a point on the foreground near the edge, LiDAR frame (m; the beam study's per-sample CSV
// gives inflation points, whose direction lies just beyond an edge: step back inside with OX OY OZ).
// OX OY OZ: the outward direction (LiDAR frame; its part along the ray is dropped).
// Environment: PULSE_SWEEP_CSV=FILE writes the per-step fractions.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <string>
#include <vector>

#include "mfcalib/calib/registration/beam_correction.hpp"
#include "mfcalib/core/atomic_file.hpp"
#include "mfcalib/core/error.hpp"
#include "mfcalib/core/lidar_model.hpp"
#include "mfcalib/sim/lidar_sim.hpp"
#include "mfcalib/sim/ray_caster.hpp"
#include "mfcalib/sim/scan_pattern.hpp"
#include "mfcalib/sim/scene.hpp"
#include "validate/beam_surfaces.hpp"

int main(int argc, char** argv) {
  using namespace mfcalib;
  if (argc < 8) {
    std::cerr << "usage: bench_pulse_sweep SCENE.glb X Y Z OX OY OZ [pulses_per_step=400] [step_sigmas=0.1] "
                 "[lidar_model=avia] [sub_rays=32] [edge_sub_rays=256] [edge_rim_share=0.5] "
                 "[edge_refinement=local|full]\n";
    return 2;
  }
  try {
    const Eigen::Vector3d P(std::atof(argv[2]), std::atof(argv[3]), std::atof(argv[4]));
    const Eigen::Vector3d O(std::atof(argv[5]), std::atof(argv[6]), std::atof(argv[7]));
    const int per_step = argc > 8 ? std::atoi(argv[8]) : 400;
    const double step = argc > 9 ? std::atof(argv[9]) : 0.1;
    const LidarModel& model = lidarModel(argc > 10 ? argv[10] : "avia");
    const int sub_rays = argc > 11 ? std::atoi(argv[11]) : 32;
    // The simulator's edge refinement (lidar_sim.hpp): pulses across the edge get this many sub-rays.
    const int edge_sub_rays = argc > 12 ? std::atoi(argv[12]) : sim::LidarSimOptions{}.edge_sub_rays;
    const double edge_rim_share = argc > 13 ? std::atof(argv[13]) : sim::LidarSimOptions{}.edge_rim_share;
    const sim::EdgeRefinement refinement =
        argc > 14 ? sim::parseEdgeRefinement(argv[14]) : sim::LidarSimOptions{}.edge_refinement;
    if (!(P.norm() > 0.1) || !(O.norm() > 0.0) || per_step < 1 || !(step > 0.0))
      throw Error("bench_pulse_sweep: the point must be over 0.1 m away, the outward direction non-zero, "
                  "pulses_per_step >= 1 and step_sigmas > 0");
    const sim::Scene scene = sim::Scene::load(argv[1]);
    const sim::SceneRayCaster caster(scene);
    const Isometry3d T = scene.rig().T_world_lidar;
    const Eigen::Vector3d d0 = P.normalized();
    const Eigen::Vector3d o = (O - O.dot(d0) * d0).normalized();
    auto cast = [&](const Eigen::Vector3d& u) {
      sim::Ray ray;
      ray.origin = T.translation().cast<float>();
      ray.direction = (T.linear() * u).normalized().cast<float>();
      sim::Hit hit;
      caster.intersect(&ray, &hit, 1);
      return hit;
    };
    // Direction at angle t (radians) from d0 along o.
    auto at = [&](double t) { return (std::cos(t) * d0 + std::sin(t) * o).normalized(); };
    const sim::Hit h0 = cast(d0);
    if (!h0.hit) throw Error(argv[1], "the central ray through the point hits nothing");
    const std::uint32_t fg = h0.object_id;
    const double fg_tolerance = validate::FootprintSamplingOptions{}.fg_tolerance_m;
    auto onFg = [&](double t) {
      const sim::Hit h = cast(at(t));
      return h.hit && (h.object_id == fg || std::abs(h.distance - h0.distance) < fg_tolerance);
    };
    // The silhouette: march out (0.05 mrad steps, up to 5 deg), then bisect.
    double lo = 0.0, hi = -1.0;
    for (double t = 5e-5; t < 0.0873; t += 5e-5) {
      if (!onFg(t)) {
        hi = t;
        break;
      }
      lo = t;
    }
    if (hi < 0.0) throw Error(argv[1], "no edge within 5 degrees of the point along the outward direction");
    for (int it = 0; it < 40; ++it) ((onFg(0.5 * (lo + hi))) ? lo : hi) = 0.5 * (lo + hi);
    const double t_edge = 0.5 * (lo + hi);
    const Eigen::Vector3d u_edge = at(t_edge);
    const double sigma = calib::beamSigmaAcross(u_edge, o, model.beam);

    // Pulses: steps from -2 to +4 sigma around the silhouette, per_step pulses each.
    const int steps_in = static_cast<int>(std::ceil(2.0 / step)), steps_out = static_cast<int>(std::ceil(4.0 / step));
    std::vector<Eigen::Vector3d> dirs;
    std::vector<double> offsets;
    for (int s = -steps_in; s <= steps_out; ++s) {
      offsets.push_back(s * step);
      for (int k = 0; k < per_step; ++k) dirs.push_back(at(t_edge + s * step * sigma));
    }
    const double rate = 1e5;
    const sim::ListPattern pattern(dirs, rate);
    sim::LidarSimOptions so;
    so.integration_time_s = 0.0;  // a ListPattern fires each direction once
    so.range_sigma_m = 0.0;  // which surface answers, not how noisily
    so.sub_rays = sub_rays;
    so.edge_sub_rays = edge_sub_rays;
    so.edge_rim_share = edge_rim_share;
    so.edge_refinement = refinement;
    const sim::LidarSimResult r = sim::simulateLidar(caster, model, pattern, T, so);
    const PointField* object = r.cloud.field("object");
    const PointField* time = r.cloud.field("time");
    if (!object || !time) throw Error("bench_pulse_sweep: the simulated cloud lacks its object and time fields");
    const bool intensity = r.cloud.hasIntensity();
    const calib::BeamCorrectionOptions prediction;  // the calibrator's defaults, as the beam study uses them
    std::vector<int> fg_hits(offsets.size(), 0);
    // The echoes as the simulator reports them, as rho cos(incidence) from the reflectivity byte: the
    // foreground's from pulses wholly on it (x <= -1.75 sigma), the background's from pulses wholly
    // off it (x >= 3.5 sigma), to set beside the surfaces the model is given.
    double fg_rho = 0.0, bg_rho = 0.0;
    int fg_n = 0, bg_n = 0;
    for (std::size_t i = 0; i < r.cloud.size(); ++i) {
      const auto pulse = static_cast<std::size_t>(std::llround(time->values[i] * rate));
      const std::size_t s = pulse / static_cast<std::size_t>(per_step);
      if (s >= offsets.size()) continue;
      const bool on_fg = static_cast<std::uint32_t>(object->values[i]) == fg;
      if (on_fg) ++fg_hits[s];
      if (intensity && on_fg && offsets[s] <= -1.75) {
        fg_rho += calib::reflectivityFromByte(r.cloud.intensity[i], prediction);
        ++fg_n;
      }
      if (intensity && !on_fg && offsets[s] >= 3.5) {
        bg_rho += calib::reflectivityFromByte(r.cloud.intensity[i], prediction);
        ++bg_n;
      }
    }
    // E[e]: trapezoid of P(fg | x) over x >= 0.
    double expected = 0.0;
    std::string csv = "offset_sigmas,fg_fraction\n";
    for (std::size_t s = 0; s < offsets.size(); ++s) {
      const double p = static_cast<double>(fg_hits[s]) / per_step;
      csv += std::to_string(offsets[s]) + "," + std::to_string(p) + "\n";
      if (offsets[s] >= 0.0 && s + 1 < offsets.size()) {
        const double q = static_cast<double>(fg_hits[s + 1]) / per_step;
        expected += 0.5 * (p + q) * step;
      }
    }
    if (const char* dump = std::getenv("PULSE_SWEEP_CSV")) writeTextAtomic(dump, csv);

    validate::FootprintSamplingOptions footprint;
    footprint.retro_gain = prediction.retro_max_reflectivity;
    sim::EchoOptions echo;
    echo.pulse_width_ns = model.pulse_width_ns;
    footprint.range_sigma_m = echo.rangeSigmaM();
    validate::EdgePrediction edge;
    const bool known = validate::predictAtEdge(caster, T, u_edge, o, u_edge, fg, model.beam, footprint, prediction, &edge);
    const calib::EdgeSurfaces& surfaces = edge.surfaces;
    const double fg_range = known ? edge.fg_range_m : h0.distance;
    const double predicted = known ? edge.inflation_m
                                   : calib::predictedInflation(fg_range, o, u_edge, model.beam, prediction, {});
    const double sigma_m = sigma * fg_range;
    std::printf("foreground object %u (%s) at %.3f m; silhouette %.4f deg from the point; footprint sigma across "
                "the edge %.4f deg (%.2f mm)\n",
                fg, fg < scene.objectNames().size() ? scene.objectNames()[fg].c_str() : "?", fg_range,
                t_edge * 180.0 / M_PI, sigma * 180.0 / M_PI, 1000.0 * sigma_m);
    std::printf("surfaces%s: fg reflectivity %.4f, bg %s\n", known ? "" : " (unknown: no sub-ray on the foreground)",
                surfaces.fg_reflectivity,
                surfaces.bg_absent ? "absent (sky)"
                                   : (std::to_string(surfaces.bg_range) + " m, reflectivity " +
                                      std::to_string(surfaces.bg_reflectivity))
                                         .c_str());
    std::printf("%d pulses per step of %.2f sigma, %zu points; reported reflectivity (rho cos) wholly on the "
                "foreground %.4f (%d points), wholly off it %.4f (%d points)\n",
                per_step, step, r.cloud.size(), fg_n ? fg_rho / fg_n : 0.0, fg_n, bg_n ? bg_rho / bg_n : 0.0, bg_n);
    std::printf("  offset [sigma]  P(fg)\n");
    for (std::size_t s = 0; s < offsets.size(); s += std::max<std::size_t>(1, static_cast<std::size_t>(0.25 / step + 0.5)))
      std::printf("  %+6.2f          %.3f\n", offsets[s], static_cast<double>(fg_hits[s]) / per_step);
    std::printf("expected inflation E[e]: simulator %.3f sigma (%.2f mm), echo model %.3f sigma (%.2f mm), "
                "predicted/measured %.3f\n",
                expected, 1000.0 * expected * sigma_m, predicted / sigma_m, 1000.0 * predicted,
                expected > 0.0 ? predicted / sigma_m / expected : 0.0);
    return 0;
  } catch (const std::exception& e) {
    std::cerr << "bench_pulse_sweep: " << e.what() << "\n";
    return 1;
  }
}
