// The benchmark's run (benchmark.hpp): every scene, then every calibration, in one process.
#include "bench/benchmark.hpp"

#include <tbb/global_control.h>
#include <tbb/task_arena.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>

#include "bench/internal.hpp"
#include "mfcalib/core/error.hpp"
#include "mfcalib/core/lidar_model.hpp"

namespace mfcalib::bench {

namespace fs = std::filesystem;

void BenchOptions::check() const {
  if (scenes.empty() && captures.empty()) throw Error("bench: no scene to simulate and no capture to calibrate");
  lidarModel(lidar_model);  // throws for an unknown name
  lidar.check();
  probe.check();
  if (width < 16 || height < 16) throw Error("bench: the image must be at least 16 x 16 pixels");
  if (samples_per_pixel < 1) throw Error("bench: samples_per_pixel must be at least 1");
  if (!(perturb_deg >= 0.0) || !(perturb_cm >= 0.0)) throw Error("bench: the perturbation must be >= 0");
  if (calibrate && !camera)
    throw Error("bench: calibrating needs the camera image (do not turn the camera off)", ExitCode::kUsage);
}

BenchReport runBench(const BenchOptions& o, const std::function<void(const std::string&)>& log) {
  o.check();
  BenchReport report;
  report.threads = static_cast<int>(std::min<std::size_t>(
      static_cast<std::size_t>(tbb::this_task_arena::max_concurrency()),
      tbb::global_control::active_value(tbb::global_control::max_allowed_parallelism)));
  double load[3] = {-1, -1, -1};
  if (getloadavg(load, 3) > 0) report.load_average = load[0];
  PeakMemory memory;
  report.memory_per_stage = memory.resettable();
  const bool temporary = o.work_dir.empty();
  const fs::path work = temporary ? fs::temp_directory_path() / ("mfcalib_bench_" + std::to_string(::getpid()))
                                  : o.work_dir;
  std::error_code ec;
  fs::create_directories(work, ec);
  if (ec) throw Error(work, "cannot create the benchmark's folder: " + ec.message());
  try {
    std::vector<fs::path> to_calibrate;
    for (const fs::path& scene : o.scenes) {
      const fs::path capture = work / ("capture-" + scene.stem().string());
      report.scenes.push_back(detail::benchScene(scene, o, capture, memory, log));
      if (o.calibrate) to_calibrate.push_back(capture);
    }
    to_calibrate.insert(to_calibrate.end(), o.captures.begin(), o.captures.end());
    for (std::size_t i = 0; i < to_calibrate.size(); ++i) {
      const fs::path out = work / ("calibration-" + std::to_string(i) + "-" + to_calibrate[i].filename().string());
      report.calibrations.push_back(detail::benchCalibrate(to_calibrate[i], o, out, memory, log));
    }
  } catch (...) {
    if (temporary) fs::remove_all(work, ec);
    throw;
  }
  if (temporary) fs::remove_all(work, ec);
  return report;
}

}  // namespace mfcalib::bench
