// Benchmark: a 1280 x 1024 camera image at 16 samples per pixel of a generated scene (target: at
// most 10 s on the project's 2-core machine). Prints the time split and the ray rates.
//   bench_camera_render [SCENE.glb] [--spp N] [--kind office] [--model none|plumb_bob|...] [--threads N]
// Without a scene file the procedural generator builds one (written to the temp folder).
#include <sys/resource.h>
#include <tbb/global_control.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <string>

#include "mfcalib/core/error.hpp"
#include "mfcalib/sim/camera_render.hpp"
#include "mfcalib/sim/scene.hpp"
#include "mfcalib/sim/scene_generator.hpp"

namespace {

/// CPU seconds of the process, all threads (the machine is shared: wall time alone misleads).
double cpuSeconds() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_utime.tv_sec + u.ru_stime.tv_sec + 1e-6 * (u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

mfcalib::CameraModel benchCamera(const std::string& model, int width, int height, double fx) {
  mfcalib::CameraModel c;
  c.width = width;
  c.height = height;
  c.fx = c.fy = fx;
  c.cx = (width - 1) / 2.0;
  c.cy = (height - 1) / 2.0;
  c.model = mfcalib::parseDistortionModel(model);
  if (c.model == mfcalib::DistortionModel::kPlumbBob) c.distortion = {-0.12, 0.03, 0.0005, -0.0003, 0.0};
  if (c.model == mfcalib::DistortionModel::kRationalPolynomial)
    c.distortion = {0.1, -0.02, 0.0005, -0.0003, 0.0, 0.25, -0.01, 0.005};
  if (c.model == mfcalib::DistortionModel::kEquidistant) {
    c.fx = c.fy = fx * 0.5;
    c.distortion = {0.02, -0.01, 0.003, -0.0005};
  }
  c.check();
  return c;
}

}  // namespace

int main(int argc, char** argv) {
  std::string scene_file, kind = "office", model = "plumb_bob";
  int spp = 16, threads = 0;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&]() -> std::string {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "%s needs a value\n", a.c_str());
        std::exit(2);
      }
      return argv[++i];
    };
    if (a == "--spp") spp = std::atoi(next().c_str());
    else if (a == "--kind") kind = next();
    else if (a == "--model") model = next();
    else if (a == "--threads") threads = std::atoi(next().c_str());
    else scene_file = a;
  }
  try {
    std::unique_ptr<tbb::global_control> limit;
    if (threads > 0) limit = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism, threads);
    int width = 1280, height = 1024;
    double fx = 1100.0;
    if (scene_file.empty()) {
      mfcalib::sim::SceneGeneratorOptions g;
      g.kind = kind;
      const auto t0 = std::chrono::steady_clock::now();
      const mfcalib::sim::GeneratedScene gen = mfcalib::sim::generateScene(g);
      scene_file = (std::filesystem::temp_directory_path() / ("bench_camera_" + kind + ".glb")).string();
      mfcalib::sim::writeSceneGlb(gen, scene_file);
      width = gen.image_width;
      height = gen.image_height;
      fx = gen.camera_fx;
      std::printf("generated %s scene: %zu triangles (%.2f s)\n", kind.c_str(), gen.triangleCount(),
                  std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    }
    const mfcalib::sim::Scene scene = mfcalib::sim::Scene::load(scene_file);
    std::printf("scene %s: %zu triangles, %zu objects, load %.3f s, BVH %.3f s\n", scene_file.c_str(),
                scene.stats().triangles, scene.stats().instances, scene.stats().load_seconds, scene.stats().bvh_seconds);
    for (const std::string& w : scene.stats().warnings) std::printf("scene warning: %s\n", w.c_str());
    const mfcalib::CameraModel cam = benchCamera(model, width, height, fx);
    mfcalib::sim::CameraRenderOptions opt;
    opt.samples_per_pixel = spp;
    const auto t0 = std::chrono::steady_clock::now();
    const double cpu0 = cpuSeconds();
    const mfcalib::sim::CameraRenderResult r = mfcalib::sim::renderCamera(scene, cam, scene.rig().T_world_camera, opt);
    const double total = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const double cpu = cpuSeconds() - cpu0;
    std::printf("camera %dx%d %s, %d spp: total %.2f s (ray table %.2f s, render %.2f s)\n", cam.width, cam.height,
                model.c_str(), spp, total, r.ray_table_seconds, r.render_seconds);
    std::printf("rays: %zu primary (incl. %d ground-truth centre rays), %zu shadow; %.2f M rays/s\n", r.primary_rays,
                cam.width * cam.height, r.shadow_rays, r.rays_per_second / 1e6);
    std::printf("CPU %.2f s (all threads): %.2f M rays per CPU-second; on 2 idle cores about %.2f s wall\n", cpu,
                static_cast<double>(r.primary_rays + r.shadow_rays) / cpu / 1e6, cpu / 2.0);
    std::printf("target <= 10 s wall: %s\n", total <= 10.0 ? "met" : "MISSED");
    mfcalib::sim::writeCameraRender(r, {std::filesystem::temp_directory_path() / "bench_camera.png", {}, {}, {}});
    return 0;
  } catch (const mfcalib::Error& e) {
    std::fprintf(stderr, "bench_camera_render: %s\n", e.what());
    return 1;
  }
}
