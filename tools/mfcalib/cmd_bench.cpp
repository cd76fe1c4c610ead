// mfcalib bench: the speed of the simulator against Embree alone on the same rays, and of the
// calibrator, stage by stage (tools/bench/benchmark.hpp, docs/performance.md). Thin: flags ->
// BenchOptions -> runBench() -> a table on stdout, JSON to --json.
#if defined(MFCALIB_HAVE_SIM) && defined(MFCALIB_HAVE_CALIB)
#include <tbb/global_control.h>

#include <cstdio>
#include <memory>
#include <optional>
#include <string>

#include "bench/benchmark.hpp"
#include "command.hpp"
#include "edge_refinement_flag.hpp"
#include "mfcalib/core/atomic_file.hpp"
#include "mfcalib/core/error.hpp"
#include "scenes_dir.hpp"

namespace {

using mfcalib::Error;
using mfcalib::ExitCode;
namespace fs = std::filesystem;

struct BenchFlags {
  mfcalib::bench::BenchOptions options;
  std::vector<std::string> scenes, captures;
  std::string scenes_dir, json, work_dir;
  bool no_camera = false;
  int threads = 0;
};

/// A scene named like a bundled one ("lab") or a file.
fs::path sceneFile(const std::string& name, const fs::path& scenes_dir) {
  if (fs::exists(name)) return name;
  const fs::path bundled = scenes_dir / (name + ".glb");
  if (fs::exists(bundled)) return bundled;
  throw Error(name, "no such scene file, and no bundled scene of that name in " + scenes_dir.string(), ExitCode::kUsage);
}

mfcalib::cli::RunFn setupBench(CLI::App& sub, const mfcalib::cli::CommonFlags& common) {
  auto f = std::make_shared<BenchFlags>();
  auto& o = f->options;
  o.lidar.integration_time_s = 30.0;
  sub.add_option("scenes", f->scenes, "Scenes to simulate: files, or bundled names (default: every bundled scene)");
  sub.add_option("--capture", f->captures, "Capture folder to calibrate (repeatable)");
  sub.add_flag("--calibrate", o.calibrate, "Also calibrate every capture the benchmark simulates");
  sub.add_option("--lidar", o.lidar_model, "LiDAR model")->capture_default_str();
  sub.add_option("--time", o.lidar.integration_time_s, "Integration time, seconds")->capture_default_str();
  sub.add_option("--sub-rays", o.lidar.sub_rays, "Sub-rays per pulse")->capture_default_str();
  sub.add_option("--edge-sub-rays", o.lidar.edge_sub_rays, "Sub-rays of a pulse across an edge (0: no refinement)")
      ->capture_default_str();
  sub.add_option("--edge-settle-tolerance", o.lidar.edge_settle_tolerance,
                 "Refinement stops when the echoes change less than this (0: all edge sub-rays)")
      ->capture_default_str();
  mfcalib::cli::addEdgeRefinementFlag(sub, o.lidar.edge_refinement);
  sub.add_flag("--no-camera", f->no_camera, "LiDAR only: no camera image");
  sub.add_option("--width", o.width, "Image width, pixels")->capture_default_str();
  sub.add_option("--height", o.height, "Image height, pixels")->capture_default_str();
  sub.add_option("--spp", o.samples_per_pixel, "Camera samples per pixel")->capture_default_str();
  sub.add_option("--probe-pulses", o.probe.pulses, "Pulses whose rays Embree traces alone")->capture_default_str();
  sub.add_option("--probe-seconds", o.probe.min_seconds, "Wall seconds of each kind of Embree query, at least")
      ->capture_default_str();
  sub.add_option("--threads", f->threads, "Threads (0: all cores)")->capture_default_str();
  sub.add_option("--work-dir", f->work_dir, "Keep the captures and calibrations here (default: a temporary folder)");
  sub.add_option("--json", f->json, "Write the figures as JSON to this file ('-': stdout, instead of the table)");
  sub.add_option("--scenes-dir", f->scenes_dir, "Folder of the bundled scenes");
  const mfcalib::cli::CommonFlags* flags = &common;
  return [f, flags]() {
    auto& o = f->options;
    const fs::path dir = mfcalib::cli::scenesDir(f->scenes_dir);
    if (f->scenes.empty() && f->captures.empty())
      for (const char* name : {"beam", "corridor", "degenerate", "facade", "lab", "office", "open", "street"})
        f->scenes.push_back(name);
    for (const std::string& s : f->scenes) o.scenes.push_back(sceneFile(s, dir));
    for (const std::string& c : f->captures) o.captures.push_back(c);
    o.camera = !f->no_camera;
    o.work_dir = f->work_dir;
    if (f->threads < 0) throw Error("--threads must be >= 0", ExitCode::kUsage);
    std::optional<tbb::global_control> limit;
    if (f->threads > 0) limit.emplace(tbb::global_control::max_allowed_parallelism, static_cast<std::size_t>(f->threads));
    const bool quiet = flags->quiet;
    const mfcalib::bench::BenchReport r = mfcalib::bench::runBench(o, [quiet](const std::string& line) {
      if (!quiet) std::fprintf(stderr, "bench: %s\n", line.c_str());
    });
    const std::string json = mfcalib::bench::reportJson(r);
    if (f->json == "-") {
      std::fputs(json.c_str(), stdout);
      return 0;
    }
    if (!f->json.empty()) mfcalib::writeTextAtomic(f->json, json);
    std::fputs(mfcalib::bench::reportTable(r).c_str(), stdout);
    return 0;
  };
}

}  // namespace

MFCALIB_REGISTER_COMMAND("bench", "Measure the simulator against Embree alone, and the calibrator, stage by stage", 80,
                         setupBench);
#endif
