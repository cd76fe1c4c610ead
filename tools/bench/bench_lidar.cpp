// bench_lidar: LiDAR simulator throughput against Embree's raw throughput on the same rays, and
// the scan patterns' field of view and coverage against integration time (CSV + PNG plot).
//
//   bench_lidar [--scene FILE.glb] [--time SECONDS] [--coverage DIR]
//
// Without --scene the generator's "lab" scene is written to a temporary file. Wall time and CPU
// time (all threads) are both reported: on a shared machine the wall time depends on the load,
// CPU time per ray does not.
#include <sys/resource.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include "mfcalib/core/atomic_file.hpp"
#include "mfcalib/core/image_io.hpp"
#include "mfcalib/core/lidar_model.hpp"
#include "mfcalib/sim/beam.hpp"
#include "mfcalib/sim/lidar_sim.hpp"
#include "mfcalib/sim/scan_pattern.hpp"
#include "mfcalib/sim/scene.hpp"
#include "mfcalib/sim/scene_generator.hpp"

namespace fs = std::filesystem;
using namespace mfcalib;
using namespace mfcalib::sim;

namespace {

struct Timer {
  std::chrono::steady_clock::time_point wall = std::chrono::steady_clock::now();
  double cpu0 = cpuSeconds();
  static double cpuSeconds() {
    rusage u{};
    getrusage(RUSAGE_SELF, &u);
    return u.ru_utime.tv_sec + u.ru_stime.tv_sec + 1e-6 * (u.ru_utime.tv_usec + u.ru_stime.tv_usec);
  }
  double wallS() const { return std::chrono::duration<double>(std::chrono::steady_clock::now() - wall).count(); }
  double cpuS() const { return cpuSeconds() - cpu0; }
};

/// The simulator's ray layout for `pulses` Avia pulses: per 16 pulses, 16 central rays, then each
/// pulse's sub-rays (lidar_sim.cpp).
std::vector<Ray> simulatorRays(const LidarModel& m, const Isometry3d& T_world_lidar, std::uint64_t pulses, int sub) {
  const auto pattern = ScanPattern::create(m);
  BeamSamplingOptions bo;
  bo.sub_rays = sub;
  const BeamSampler sampler(m.beam, bo);
  std::vector<Ray> rays;
  rays.reserve(pulses * (1 + sub));
  const Eigen::Matrix3f R = T_world_lidar.rotation().cast<float>();
  const Eigen::Vector3f o = T_world_lidar.translation().cast<float>();
  std::vector<Eigen::Vector3d> dirs(sub);
  std::vector<double> w(sub);
  const float tfar = static_cast<float>(m.max_range_m * 1.05);
  for (std::uint64_t first = 0; first < pulses; first += 16) {
    const std::uint64_t n = std::min<std::uint64_t>(16, pulses - first);
    for (std::uint64_t k = 0; k < n; ++k)
      rays.push_back({o, R * pattern->pulse(first + k).direction.cast<float>(), 0.0f, tfar});
    for (std::uint64_t k = 0; k < n; ++k) {
      sampler.directions(pattern->pulse(first + k).direction, 1, first + k, dirs.data(), w.data());
      for (int j = 0; j < sub; ++j) rays.push_back({o, R * dirs[j].cast<float>(), 0.0f, tfar});
    }
  }
  return rays;
}

void benchThroughput(const Scene& scene, double seconds) {
  const LidarModel& m = lidarModel("avia");
  const auto pattern = ScanPattern::create(m);
  const int threads = tbb::this_task_arena::max_concurrency();
  double load[3] = {0, 0, 0};
  if (getloadavg(load, 3) < 0) load[0] = -1;
  std::printf("threads %d, load average %.1f (wall times depend on it; CPU times do not)\n", threads, load[0]);

  LidarSimOptions o;
  o.integration_time_s = seconds;
  Timer t;
  const LidarSimResult r = simulateLidar(SceneRayCaster(scene), m, *pattern, scene.rig().T_world_lidar, o);
  const double wall = t.wallS(), cpu = t.cpuS();
  const double sub_rays = static_cast<double>(r.pulses) * o.sub_rays;
  std::printf("simulator: %.2f s Avia, %llu pulses x (%d sub-rays + central) -> %zu points\n", seconds,
              static_cast<unsigned long long>(r.pulses), o.sub_rays, r.cloud.size());
  std::printf("  wall %.2f s: %.2f M sub-rays/s, %.1f k pulses/s, %.2f M rays/s (incl. central)\n", wall,
              sub_rays / wall / 1e6, r.pulses / wall / 1e3, r.rays_traced / wall / 1e6);
  std::printf("  cpu  %.2f s: %.2f M sub-rays per cpu-s, %.1f k pulses per cpu-s\n", cpu, sub_rays / cpu / 1e6,
              r.pulses / cpu / 1e3);
  const double pulses_30s = 30.0 * m.points_per_second;
  std::printf("  30 s Avia (%.1f M pulses) projected: %.1f s wall at this load, %.1f s on 2 idle cores\n",
              pulses_30s / 1e6, pulses_30s / (r.pulses / wall), pulses_30s / (r.pulses / cpu) / 2.0);

  // The same rays through Embree alone: 16-wide packets (as the simulator issues them) and one by one.
  const std::uint64_t pulses = std::min<std::uint64_t>(r.pulses, 60000);
  const std::vector<Ray> rays = simulatorRays(m, scene.rig().T_world_lidar, pulses, o.sub_rays);
  std::vector<Hit> hits(rays.size());
  const std::size_t batch = 16 * (1 + static_cast<std::size_t>(o.sub_rays));
  Timer tp;
  tbb::parallel_for(std::size_t{0}, (rays.size() + batch - 1) / batch, [&](std::size_t b) {
    const std::size_t begin = b * batch, n = std::min(batch, rays.size() - begin);
    scene.intersect(rays.data() + begin, hits.data() + begin, n);
  });
  const double packet_wall = tp.wallS(), packet_cpu = tp.cpuS();
  Timer ts;
  tbb::parallel_for(std::size_t{0}, rays.size(), [&](std::size_t i) { scene.intersect(&rays[i], &hits[i], 1); });
  const double single_wall = ts.wallS(), single_cpu = ts.cpuS();
  const double n = static_cast<double>(rays.size());
  const double sim_cpu_rate = r.rays_traced / cpu, packet_rate = n / packet_cpu, single_rate = n / single_cpu;
  std::printf("embree alone on %zu of these rays (Scene::intersect):\n", rays.size());
  std::printf("  rtcIntersect16 packets: %.2f M rays per cpu-s (wall %.2f s)\n", packet_rate / 1e6, packet_wall);
  std::printf("  rtcIntersect1 one by one: %.2f M rays per cpu-s (wall %.2f s)\n", single_rate / 1e6, single_wall);
  std::printf("  simulator reaches %.0f%% of packet throughput and %.0f%% of single-ray throughput\n",
              100.0 * sim_cpu_rate / packet_rate, 100.0 * sim_cpu_rate / single_rate);
}

/// A log-time plot of the coverage curves: white background, grey grid, one colour per model.
void plotCoverage(const fs::path& file, const std::vector<std::pair<std::string, CoverageResult>>& curves) {
  Image8 img;
  img.width = 640;
  img.height = 400;
  img.channels = 3;
  img.data.assign(static_cast<std::size_t>(img.width) * img.height * 3, 255);
  const int x0 = 50, x1 = 620, y0 = 370, y1 = 20;
  auto put = [&](int x, int y, const std::uint8_t* c) {
    if (x < 0 || y < 0 || x >= img.width || y >= img.height) return;
    std::memcpy(&img.data[(static_cast<std::size_t>(y) * img.width + x) * 3], c, 3);
  };
  const double lt0 = std::log10(0.1), lt1 = std::log10(30.0);
  auto px = [&](double t) { return x0 + static_cast<int>((std::log10(t) - lt0) / (lt1 - lt0) * (x1 - x0)); };
  auto py = [&](double f) { return y0 - static_cast<int>(f * (y0 - y1)); };
  const std::uint8_t grey[3] = {210, 210, 210}, black[3] = {0, 0, 0};
  for (double t : {0.1, 0.2, 0.5, 1.0, 2.0, 5.0, 10.0, 20.0, 30.0})
    for (int y = y1; y <= y0; ++y) put(px(t), y, grey);
  for (int k = 0; k <= 10; ++k)
    for (int x = x0; x <= x1; ++x) put(x, py(k / 10.0), grey);
  for (int x = x0; x <= x1; ++x) put(x, y0, black);
  for (int y = y1; y <= y0; ++y) put(x0, y, black);
  const std::uint8_t colours[4][3] = {{200, 30, 30}, {30, 90, 200}, {30, 150, 60}, {200, 130, 0}};
  for (std::size_t c = 0; c < curves.size(); ++c) {
    const auto& pts = curves[c].second.curve;
    for (std::size_t i = 0; i + 1 < pts.size(); ++i) {
      const int steps = 200;
      for (int s = 0; s <= steps; ++s) {
        const double a = static_cast<double>(s) / steps;
        const double lt = (1 - a) * std::log10(pts[i].time_s) + a * std::log10(pts[i + 1].time_s);
        const double f = (1 - a) * pts[i].fraction + a * pts[i + 1].fraction;
        const int x = px(std::pow(10.0, lt)), y = py(f);
        for (int dy = -1; dy <= 1; ++dy)
          for (int dx = -1; dx <= 1; ++dx) put(x + dx, y + dy, colours[c % 4]);
      }
    }
  }
  writeImage8(file, img);
}

void benchCoverage(const fs::path& dir) {
  fs::create_directories(dir);
  std::vector<std::pair<std::string, CoverageResult>> curves;
  std::ostringstream csv;  // written at the end, atomically
  csv << "model,cell_deg,time_s,fraction,pulses\n";
  for (const char* name : {"avia", "mid40", "mid70", "horizon"}) {
    const LidarModel& m = lidarModel(name);
    const auto p = ScanPattern::create(m);
    const FovResult f = measureFov(*p, 10.0);
    std::printf("%-8s FOV over 10 s: %.2f x %.2f deg (table %.1f x %.1f), rate %.0f pts/s (table %.0f)\n", name,
                f.horizontal_deg, f.vertical_deg, m.fov_horizontal_deg, m.fov_vertical_deg, f.measured_rate,
                m.points_per_second);
    CoverageOptions o;
    o.cell_deg = 0.1;
    o.times_s = {0.1, 0.2, 0.5, 1.0, 2.0, 5.0, 10.0, 20.0, 30.0};
    o.fov_horizontal_deg = m.fov_horizontal_deg;
    o.fov_vertical_deg = m.fov_vertical_deg;
    o.rectangular = std::string(name) == "horizon";
    const CoverageResult c = measureCoverage(*p, o);
    std::printf("  coverage (%.1f deg cells, %zu in the %s FOV):", o.cell_deg, c.cells_in_fov,
                o.rectangular ? "rectangular" : "elliptical");
    for (const CoveragePoint& q : c.curve) {
      std::printf(" %gs %.1f%%", q.time_s, 100.0 * q.fraction);
      csv << name << "," << o.cell_deg << "," << q.time_s << "," << q.fraction << "," << q.pulses << "\n";
    }
    std::printf("\n");
    curves.emplace_back(name, c);
  }
  writeTextAtomic(dir / "lidar_coverage.csv", csv.str());
  plotCoverage(dir / "lidar_coverage.png", curves);
  std::printf("wrote %s and %s (red avia, blue mid40, green mid70, orange horizon; log time 0.1-30 s)\n",
              (dir / "lidar_coverage.csv").string().c_str(), (dir / "lidar_coverage.png").string().c_str());
}

}  // namespace

int main(int argc, char** argv) {
  fs::path scene_file, coverage_dir;
  double seconds = 1.0;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--scene" && i + 1 < argc) scene_file = argv[++i];
    else if (a == "--time" && i + 1 < argc) seconds = std::stod(argv[++i]);
    else if (a == "--coverage" && i + 1 < argc) coverage_dir = argv[++i];
    else {
      std::fprintf(stderr, "usage: bench_lidar [--scene FILE.glb] [--time SECONDS] [--coverage DIR]\n");
      return 2;
    }
  }
  try {
    if (!coverage_dir.empty()) {
      benchCoverage(coverage_dir);
      return 0;
    }
    fs::path tmp;
    if (scene_file.empty()) {
      tmp = fs::temp_directory_path() / ("mfcalib_bench_lidar_" + std::to_string(::getpid()) + ".glb");
      SceneGeneratorOptions g;
      g.kind = "lab";
      writeSceneGlb(generateScene(g), tmp);
      scene_file = tmp;
    }
    const Scene scene = Scene::load(scene_file);
    std::printf("scene %s: %zu triangles\n", scene_file.string().c_str(), scene.stats().triangles);
    benchThroughput(scene, seconds);
    if (!tmp.empty()) fs::remove(tmp);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_lidar: %s\n", e.what());
    return 1;
  }
  return 0;
}
