// mfcalib simulate: scan a glTF scene with a simulated LiDAR, render the camera, write a capture
// folder with exact ground truth. Thin: flags -> SimulateOptions -> simulateCapture() -> summary.
// With a population member (--population-seed ...), the member's options (simulateOptionsFor), and
// its scene generated into the capture folder when no SCENE is given.
#if defined(MFCALIB_HAVE_SIM)
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <memory>
#include <mutex>
#include <string>

#include "command.hpp"
#include "edge_refinement_flag.hpp"
#include "mfcalib/core/atomic_file.hpp"
#include "mfcalib/core/error.hpp"
#include "mfcalib/core/lidar_model.hpp"
#include "mfcalib/sim/scene_population.hpp"
#include "mfcalib/sim/simulate.hpp"
#include "population_flags.hpp"

namespace {

using mfcalib::Error;
using mfcalib::ExitCode;

struct SimulateFlags {
  mfcalib::sim::SimulateOptions options;
  std::string scene, output, rig, return_mode = "strongest";
  bool no_image = false, list_models = false;
  mfcalib::cli::PopulationFlags population;
  std::vector<CLI::Option*> member_owned;  ///< flags a population member sets itself
  CLI::Option *time = nullptr, *seed = nullptr;
  std::filesystem::path scene_temporary;  ///< a member's scene until its capture is written
};

/// The member's capture options under the flags: --time and --seed may override the member's,
/// the camera and LiDAR flags may not (the capture would no longer be the member's).
void applyMember(SimulateFlags* f) {
  for (const CLI::Option* opt : f->member_owned)
    if (opt->count() > 0)
      throw Error(opt->get_name() + " is set by the population member; leave it out", ExitCode::kUsage);
  const mfcalib::sim::PopulationMember m = f->population.member();
  auto& o = f->options;
  const double time = o.lidar.integration_time_s;
  const std::uint64_t seed = o.lidar.seed;
  o = mfcalib::sim::simulateOptionsFor(m, o);
  if (f->time->count() > 0) o.lidar.integration_time_s = time;
  if (f->seed->count() > 0) o.lidar.seed = seed;
  namespace fs = std::filesystem;
  const std::string member_json = m.toJson();
  std::string glb;
  if (f->scene.empty()) {  // the member's own scene, written into its capture folder with it
    const std::vector<std::uint8_t> bytes = mfcalib::sim::encodeGlb(mfcalib::sim::generateMember(m));
    glb.assign(bytes.begin(), bytes.end());
    // The loader reads a file: a temporary beside the capture folder until the folder is written.
    const fs::path out = fs::path(f->output);
    const fs::path name = out.filename().empty() ? out.parent_path().filename() : out.filename();
    f->scene_temporary = fs::absolute(out).parent_path() / ("." + name.string() + ".member-" + std::to_string(::getpid()) + ".glb");
    mfcalib::writeTextAtomic(f->scene_temporary, glb);
    f->scene = f->scene_temporary.string();
  }
  o.extra_files = [member_json, glb](const fs::path& dir) {
    if (!glb.empty()) mfcalib::writeTextAtomic(dir / "scene.glb", glb);
    mfcalib::writeTextAtomic(dir / "member.json", member_json);
  };
}

/// A one-line progress bar on stderr, redrawn when the percentage changes.
class ProgressBar {
 public:
  void update(const std::string& stage, double f) {
    std::lock_guard<std::mutex> lock(mutex_);
    const int percent = static_cast<int>(f * 100.0 + 0.5);
    if (stage == stage_ && percent == percent_) return;
    stage_ = stage;
    percent_ = percent;
    const int width = 30, filled = percent * width / 100;
    std::fprintf(stderr, "\r%-7s [%s%s] %3d%%", stage.c_str(), std::string(filled, '#').c_str(),
                 std::string(width - filled, ' ').c_str(), percent);
    if (stage == "write" && percent == 100) std::fprintf(stderr, "\n");
    std::fflush(stderr);
  }

 private:
  std::mutex mutex_;
  std::string stage_;
  int percent_ = -1;
};

void printSummary(const mfcalib::sim::SimulateResult& r) {
  const auto& l = r.label_counts;
  std::printf("%s: %zu points from %llu pulses (%s, %llu without echo); labels: %llu true, %llu inflation, "
              "%llu bleeding, %llu erosion\n",
              r.capture_dir.string().c_str(), r.points, static_cast<unsigned long long>(r.pulses), r.lidar_model.c_str(),
              static_cast<unsigned long long>(r.pulses_no_echo), static_cast<unsigned long long>(l[0]),
              static_cast<unsigned long long>(l[1]), static_cast<unsigned long long>(l[2]),
              static_cast<unsigned long long>(l[3]));
  if (r.pulses_refined > 0)
    std::printf("edge refinement: %llu pulses (%.1f%%) traced again with more sub-rays, %llu of them settled early, "
                "%llu edge sub-rays traced\n",
              static_cast<unsigned long long>(r.pulses_refined),
              r.pulses > 0 ? 100.0 * static_cast<double>(r.pulses_refined) / static_cast<double>(r.pulses) : 0.0,
              static_cast<unsigned long long>(r.pulses_refined_settled),
              static_cast<unsigned long long>(r.edge_rays_traced));
  std::printf("lidar %.2f s (%.2f M rays/s, %.0f k pulses/s), camera %.2f s, load %.2f s, write %.2f s, wall %.2f s\n",
              r.lidar_seconds, r.lidar_rays_per_second / 1e6, r.lidar_pulses_per_second / 1e3, r.camera_seconds,
              r.load_seconds, r.write_seconds, r.wall_seconds);
  for (const std::string& w : r.warnings) std::printf("warning: %s\n", w.c_str());
}

mfcalib::cli::RunFn setupSimulate(CLI::App& sub, const mfcalib::cli::CommonFlags& common) {
  auto f = std::make_shared<SimulateFlags>();
  auto& o = f->options;
  sub.add_option("scene", f->scene, "Scene (.glb or .gltf) with a lidar and a camera node (or a rig YAML)");
  sub.add_option("-o,--output", f->output, "Capture folder to write (created if missing)");
  sub.add_option("--rig", f->rig, "Rig YAML (default: SCENE.rig.yaml if present, else the glTF nodes)");
  f->member_owned.push_back(
      sub.add_option("--lidar", o.lidar_model, "LiDAR model (see --list-models)")->capture_default_str());
  f->time = sub.add_option("--time", o.lidar.integration_time_s, "Integration time, seconds (the paper accumulates 30 s)")
                ->capture_default_str();
  sub.add_option("--sub-rays", o.lidar.sub_rays, "Sub-rays per pulse (256 for reference runs; 1 = thin beam)")
      ->capture_default_str();
  sub.add_option("--edge-sub-rays", o.lidar.edge_sub_rays,
                 "Sub-rays of a pulse whose footprint straddles an edge (<= --sub-rays: no refinement)")
      ->capture_default_str();
  sub.add_option("--edge-settle-tolerance", o.lidar.edge_settle_tolerance,
                 "A refined pulse stops when its echoes change less than this (amplitude fraction; range in pulse "
                 "range sigmas); 0: all edge sub-rays")
      ->capture_default_str();
  mfcalib::cli::addEdgeRefinementFlag(sub, o.lidar.edge_refinement);
  sub.add_option("--return-mode", f->return_mode, "strongest | first | dual")->capture_default_str();
  sub.add_option("--range-noise", o.lidar.range_sigma_m, "Range noise 1-sigma, metres (< 0: the model's)")
      ->capture_default_str();
  f->seed = sub.add_option("--seed", o.lidar.seed, "Random seed (LiDAR and camera noise)")->capture_default_str();
  f->member_owned.push_back(
      sub.add_option("--camera-model", o.camera.distortion, "none | plumb_bob | rational_polynomial | equidistant")
          ->capture_default_str());
  f->member_owned.push_back(
      sub.add_option("--distortion", o.camera.coefficients, "Distortion coefficients, OpenCV order (default: documented)"));
  f->member_owned.push_back(sub.add_option("--width", o.camera.width, "Image width, pixels")->capture_default_str());
  f->member_owned.push_back(sub.add_option("--height", o.camera.height, "Image height, pixels")->capture_default_str());
  f->member_owned.push_back(
      sub.add_option("--focal", o.camera.focal_px, "Focal length, pixels (0: from the scene's camera, else 900)")
          ->capture_default_str());
  sub.add_option("--spp", o.render.samples_per_pixel, "Camera samples per pixel")->capture_default_str();
  sub.add_flag("--no-image", f->no_image, "LiDAR only: no camera image");
  sub.add_flag("--list-models", f->list_models, "List the LiDAR models and exit");
  f->population.add(sub);
  const mfcalib::cli::CommonFlags* flags = &common;
  return [f, flags]() {
    if (f->list_models) {
      for (const std::string& name : mfcalib::lidarModelNames())
        std::printf("%-8s %s\n", name.c_str(), mfcalib::lidarModel(name).description.c_str());
      return 0;
    }
    if (f->output.empty()) throw Error("give the capture folder with -o DIR", ExitCode::kUsage);
    struct RemoveTemporary {  // a member's scene file, once its capture holds it (or on an error)
      const std::filesystem::path& file;
      ~RemoveTemporary() {
        std::error_code ec;
        if (!file.empty()) std::filesystem::remove(file, ec);
      }
    } temporary{f->scene_temporary};
    if (f->population.active()) applyMember(f.get());
    if (f->scene.empty()) throw Error("give a SCENE file (.glb or .gltf)", ExitCode::kUsage);
    auto& o = f->options;
    // Every option is checked before the scene is even read: a bad value is exit 2 at once, not
    // std::bad_alloc (--time 1e7) or a failure minutes later.
    mfcalib::cli::rethrowAsUsage([&] {
      o.scene = f->scene;
      o.output_dir = f->output;
      o.rig_yaml = f->rig;
      o.lidar.return_mode = mfcalib::sim::parseReturnMode(f->return_mode);
      o.render.seed = o.lidar.seed;  // (a member's capture seed, or --seed)
      o.camera.enabled = !f->no_image;
      o.check();
      mfcalib::checkFolderReplaceable(o.output_dir, "capture.yaml");
    });
    ProgressBar bar;
    if (!flags->quiet && ::isatty(STDERR_FILENO))
      o.progress = [&bar](const std::string& stage, double fraction) { bar.update(stage, fraction); };
    const mfcalib::sim::SimulateResult r = mfcalib::sim::simulateCapture(o);
    printSummary(r);
    return 0;
  };
}

}  // namespace

MFCALIB_REGISTER_COMMAND("simulate", "Simulate a LiDAR + camera capture of a glTF scene, with exact ground truth", 30,
                         setupSimulate);
#endif
