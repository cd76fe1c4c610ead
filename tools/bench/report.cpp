// The benchmark's report as JSON and as plain-text tables (benchmark.hpp).
#include <cstdio>
#include <nlohmann/json.hpp>

#include "bench/benchmark.hpp"

namespace mfcalib::bench {
namespace {

nlohmann::json stagesJson(const std::vector<StageFigure>& stages) {
  nlohmann::json a = nlohmann::json::array();
  for (const StageFigure& s : stages) {
    nlohmann::json j = {{"stage", s.stage}, {s.thread_seconds ? "thread_seconds" : "seconds", s.seconds}};
    if (s.peak_mb >= 0) j["peak_mb"] = s.peak_mb;
    a.push_back(j);
  }
  return a;
}

std::string format(const char* fmt, double a, double b = 0, double c = 0, double d = 0) {
  char buf[256];
  std::snprintf(buf, sizeof buf, fmt, a, b, c, d);
  return buf;
}

std::string mb(double v) { return v < 0 ? "-" : format("%.0f", v); }

nlohmann::json probeJson(const sim::EmbreeProbeResult& p) {
  return {{"pulses", p.pulses},
          {"rays", p.rays},
          {"first_pass_rays", p.first_pass_rays},
          {"pulses_refined", p.pulses_refined},
          {"hit_fraction", p.hit_fraction},
          {"single_rays_per_second", p.single_rays_per_second},
          {"packet16_rays_per_second", p.packet16_rays_per_second},
          {"packet8_rays_per_second", p.packet8_rays_per_second},
          {"scene_intersect_rays_per_second", p.scene_intersect_rays_per_second}};
}

}  // namespace

std::string reportJson(const BenchReport& r) {
  nlohmann::json j;
  j["threads"] = r.threads;
  j["load_average"] = r.load_average;
  j["memory_per_stage"] = r.memory_per_stage;
  j["scenes"] = nlohmann::json::array();
  for (const SceneBench& s : r.scenes) {
    j["scenes"].push_back(
        {{"scene", s.scene.string()},
         {"triangles", s.triangles},
         {"embree", probeJson(s.raw)},
         {"embree_after", probeJson(s.raw_after)},
         {"packet16_rays_per_second", s.packet16_rays_per_second},
         {"probe_drift", s.probe_drift},
         {"simulator",
          {{"pulses", s.pulses},
           {"rays", s.rays},
           {"points", s.points},
           {"pulses_refined", s.pulses_refined},
           {"pulses_refined_settled", s.pulses_refined_settled},
           {"edge_rays_traced", s.edge_rays_traced},
           {"lidar_wall_seconds", s.lidar_wall_s},
           {"pulses_per_second", s.pulses_per_second},
           {"rays_per_second", s.rays_per_second},
           {"fraction_of_packet_rate", s.fraction_of_packet_rate},
           {"trace_rays_per_second", s.trace_rays_per_second},
           {"wall_seconds", s.wall_s},
           {"peak_mb", s.peak_mb},
           {"stages", stagesJson(s.stages)}}}});
  }
  j["calibrations"] = nlohmann::json::array();
  for (const CalibrateBench& c : r.calibrations) {
    j["calibrations"].push_back({{"capture", c.capture.string()},
                                 {"points", c.points},
                                 {"converged", c.converged},
                                 {"rotation_error_deg", c.rotation_error_deg},
                                 {"translation_error_cm", c.translation_error_cm},
                                 {"wall_seconds", c.wall_s},
                                 {"to_result_seconds", c.to_result_s},
                                 {"peak_mb", c.peak_mb},
                                 {"stages", stagesJson(c.stages)}});
  }
  return j.dump(2) + "\n";
}

std::string reportTable(const BenchReport& r) {
  std::string t = format("%.0f threads, load average %.1f at the start\n", r.threads, r.load_average) +
                  (r.memory_per_stage ? "" : "(peak memory: the process's peak so far; it could not be reset)\n");
  if (!r.scenes.empty()) {
    // Embree alone (the probe before the simulation, packet16 also after it), then the simulator.
    t += "\nscene        embree M rays/s: single  packet16 before/after  packet8  Scene::intersect | simulator:"
         " pulses/s  M rays/s  trace M rays/s  of packet16  lidar s  wall s  peak MB  refined\n";
    for (const SceneBench& s : r.scenes) {
      char line[512];
      std::snprintf(line, sizeof line,
                    "%-12s %23.1f %9.1f / %-9.1f %8.1f %17.1f | %18.0f %9.2f %15.2f %11.0f%% %8.2f %7.2f %8s %7.1f%%\n",
                    s.scene.stem().string().c_str(), s.raw.single_rays_per_second / 1e6,
                    s.raw.packet16_rays_per_second / 1e6, s.raw_after.packet16_rays_per_second / 1e6,
                    s.raw.packet8_rays_per_second / 1e6, s.raw.scene_intersect_rays_per_second / 1e6,
                    s.pulses_per_second, s.rays_per_second / 1e6, s.trace_rays_per_second / 1e6,
                    100.0 * s.fraction_of_packet_rate, s.lidar_wall_s, s.wall_s, mb(s.peak_mb).c_str(),
                    s.pulses > 0 ? 100.0 * static_cast<double>(s.pulses_refined) / static_cast<double>(s.pulses) : 0.0);
      t += line;
    }
    t += "\nsimulator stages (thread-s: summed over the threads; s: wall)\nscene       ";
    for (const StageFigure& st : r.scenes.front().stages) t += " | " + st.stage;
    t += "\n";
    for (const SceneBench& s : r.scenes) {
      char name[64];
      std::snprintf(name, sizeof name, "%-12s", s.scene.stem().string().c_str());
      t += name;
      for (const StageFigure& st : s.stages) t += " | " + format("%.2f", st.seconds) + (st.thread_seconds ? " thread-s" : " s");
      t += "\n";
    }
  }
  for (const CalibrateBench& c : r.calibrations) {
    t += "\ncalibration of " + c.capture.string() + ": " + format("%.0f", static_cast<double>(c.points)) +
         " points, " + (c.converged ? "converged" : "not converged");
    if (c.rotation_error_deg >= 0) t += format(", %.3f deg / %.2f cm from the truth", c.rotation_error_deg, c.translation_error_cm);
    t += format(", %.2f s wall (result after %.2f s), peak ", c.wall_s, c.to_result_s) + mb(c.peak_mb) + " MB\n";
    for (const StageFigure& s : c.stages) {
      char line[256];
      std::snprintf(line, sizeof line, "  %-24s %8.3f s  peak %6s MB\n", s.stage.c_str(), s.seconds, mb(s.peak_mb).c_str());
      t += line;
    }
  }
  return t;
}

}  // namespace mfcalib::bench
