// One simulated capture (simulate.hpp): scene -> LiDAR + camera -> capture folder.
#include "mfcalib/sim/simulate.hpp"
#include "mfcalib/sim/top_view.hpp"

#include <chrono>
#include <cmath>
#include <future>
#include <nlohmann/json.hpp>
#include <sstream>

#include "mfcalib/core/atomic_file.hpp"
#include "mfcalib/core/camera_io.hpp"
#include "mfcalib/core/capture.hpp"
#include "mfcalib/core/error.hpp"
#include "mfcalib/core/extrinsic_io.hpp"
#include "mfcalib/core/point_cloud_io.hpp"
#include "mfcalib/sim/lidar_sink.hpp"

namespace mfcalib::sim {
namespace {

// Option ranges (checked before any work): what the simulator can hold in memory on an ordinary
// machine, far beyond any calibration capture (the paper's is 30 s of an Avia: 7.2 M pulses).
constexpr int kMaxImageSide = 16384;
constexpr double kMaxImagePixels = 67108864.0;  // 2^26, 8192 x 8192
constexpr double kMaxIntegrationTimeS = 3600.0;
constexpr double kMaxPulses = 268435456.0;  // 2^28

std::string formatValue(double v) {
  std::ostringstream os;
  os << v;
  return os.str();
}

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

std::vector<double> defaultCoefficients(DistortionModel m) {
  switch (m) {
    case DistortionModel::kNone: return {};
    case DistortionModel::kPlumbBob: return {-0.12, 0.06, 5e-4, -3e-4, 0.0};
    case DistortionModel::kRationalPolynomial: return {-0.12, 0.06, 5e-4, -3e-4, 0.0, 0.02, 0.0, 0.0};
    case DistortionModel::kEquidistant: return {0.02, -0.005, 0.001, 0.0};
  }
  return {};
}

nlohmann::json matrixJson(const Isometry3d& T) {
  nlohmann::json rows = nlohmann::json::array();
  for (int r = 0; r < 4; ++r) rows.push_back({T(r, 0), T(r, 1), T(r, 2), T(r, 3)});
  return rows;
}

nlohmann::json configJson(const SimulateOptions& o, const LidarModel& m, const CameraModel& cam,
                          const LidarSimResult& lidar) {
  nlohmann::json j;
  j["scene"] = o.scene.string();
  j["rig_yaml"] = o.rig_yaml.string();
  const LidarSimOptions& l = o.lidar;
  j["lidar"] = {{"model", m.name},
                {"integration_time_s", l.integration_time_s},
                {"first_pulse", l.first_pulse},
                {"sub_rays", l.sub_rays},
                {"edge_sub_rays", l.edge_sub_rays},
                {"edge_rim_share", l.edge_rim_share},
                {"edge_settle_tolerance", l.edge_settle_tolerance},
                {"edge_refinement", edgeRefinementName(l.edge_refinement)},
                {"rotate_beam_per_pulse", l.rotate_beam_per_pulse},
                {"return_mode", returnModeName(l.return_mode)},
                {"range_sigma_m", lidar.range_sigma_m},
                {"seed", l.seed},
                {"detection_threshold", lidar.detection_threshold},
                {"pulse_width_ns", l.pulse_width_ns > 0 ? l.pulse_width_ns : m.pulse_width_ns},
                {"retro_gain", l.retro_gain},
                {"label_tolerance_m", l.label_tolerance_m},
                {"points_per_second", m.points_per_second},
                {"beam", {{"divergence_vertical_deg", m.beam.divergence_vertical_deg},
                          {"divergence_horizontal_deg", m.beam.divergence_horizontal_deg},
                          {"orientation_deg", m.beam.orientation_deg},
                          {"divergence_is_fwhm", m.beam.divergence_is_fwhm},
                          {"tail_sigmas", m.beam.tail_sigmas}}},
                {"min_range_m", m.min_range_m},
                {"max_range_m", m.max_range_m},
                {"sources", m.sources}};
  const CameraRenderOptions& r = o.render;
  j["camera"] = {{"enabled", o.camera.enabled},
                 {"distortion", distortionModelName(cam.model)},
                 {"width", cam.width},
                 {"height", cam.height},
                 {"fx", cam.fx},
                 {"fy", cam.fy},
                 {"cx", cam.cx},
                 {"cy", cam.cy},
                 {"coefficients", cam.distortion},
                 {"samples_per_pixel", r.samples_per_pixel},
                 {"seed", r.seed},
                 {"sun_direction", {r.sun_direction.x(), r.sun_direction.y(), r.sun_direction.z()}},
                 {"ambient_gradient", {r.ambient_gradient.x(), r.ambient_gradient.y(), r.ambient_gradient.z()}},
                 {"sun_irradiance", r.sun_irradiance},
                 {"ambient", r.ambient},
                 {"shadows", r.shadows},
                 {"exposure", r.exposure},
                 {"noise", r.noise},
                 {"full_well", r.full_well},
                 {"read_noise", r.read_noise},
                 {"gamma", r.gamma},
                 {"channels", r.channels}};
  return j;
}

}  // namespace

void SimulateCameraOptions::check() const {
  if (width <= 0 || height <= 0 || width > kMaxImageSide || height > kMaxImageSide)
    throw Error("camera: width and height must be in [1, " + std::to_string(kMaxImageSide) + "] pixels (got " +
                std::to_string(width) + " x " + std::to_string(height) + ")");
  if (static_cast<double>(width) * height > kMaxImagePixels)
    throw Error("camera: " + std::to_string(width) + " x " + std::to_string(height) + " pixels is over the " +
                std::to_string(static_cast<long long>(kMaxImagePixels) >> 20) + " M pixels the renderer accepts");
  if (!(focal_px >= 0.0) || !std::isfinite(focal_px)) throw Error("camera: focal_px must be >= 0");
  for (double c : coefficients)
    if (!std::isfinite(c)) throw Error("camera: distortion coefficients must be finite");
  const DistortionModel m = parseDistortionModel(distortion);
  if (!coefficients.empty() && static_cast<int>(coefficients.size()) != distortionSize(m))
    throw Error("camera: " + distortion + " takes " + std::to_string(distortionSize(m)) + " coefficients, got " +
                std::to_string(coefficients.size()));
}

void SimulateOptions::check() const {
  if (scene.empty()) throw Error("simulate: no scene file given", ExitCode::kUsage);
  if (output_dir.empty()) throw Error("simulate: no output folder given", ExitCode::kUsage);
  const LidarModel& model = lidarModel(lidar_model);  // throws for unknown names
  lidar.check();
  // Before anything is allocated: the cloud takes about 110 bytes per pulse that returns.
  if (lidar.integration_time_s > kMaxIntegrationTimeS ||
      lidar.integration_time_s * model.points_per_second > kMaxPulses)
    throw Error("lidar: integration_time_s " + formatValue(lidar.integration_time_s) + " s at " +
                formatValue(model.points_per_second) + " pulses/s is beyond the simulator's limit (at most " +
                formatValue(kMaxIntegrationTimeS) + " s and " + std::to_string(static_cast<long long>(kMaxPulses)) +
                " pulses)");
  camera.check();
  if (camera.enabled) render.check();
}

CameraModel makeSimulatedCamera(const SimulateCameraOptions& o, double scene_yfov_rad) {
  o.check();
  CameraModel c;
  c.width = o.width;
  c.height = o.height;
  double f = o.focal_px;
  if (f == 0.0) f = scene_yfov_rad > 0.0 ? 0.5 * o.height / std::tan(0.5 * scene_yfov_rad) : 900.0;
  c.fx = c.fy = f;
  c.cx = 0.5 * (o.width - 1);
  c.cy = 0.5 * (o.height - 1);
  c.model = parseDistortionModel(o.distortion);
  c.distortion = o.coefficients.empty() ? defaultCoefficients(c.model) : o.coefficients;
  c.check();
  return c;
}

std::string SimulateResult::toJson() const {
  nlohmann::json j;
  j["capture_dir"] = capture_dir.string();
  j["lidar_model"] = lidar_model;
  j["T_camera_lidar"] = matrixJson(T_camera_lidar);
  j["points"] = points;
  j["labels"] = {{"true", label_counts[kLabelTrue]},
                 {"inflation", label_counts[kLabelInflation]},
                 {"bleeding", label_counts[kLabelBleeding]},
                 {"erosion", label_counts[kLabelErosion]}};
  j["pulses"] = pulses;
  j["pulses_no_echo"] = pulses_no_echo;
  j["rays_traced"] = rays_traced;
  j["pulses_refined"] = pulses_refined;
  j["pulses_refined_settled"] = pulses_refined_settled;
  j["edge_rays_traced"] = edge_rays_traced;
  j["lidar_seconds"] = lidar_seconds;
  j["lidar_stage_thread_seconds"] = {{"pattern", lidar_stages.pattern}, {"beam", lidar_stages.beam},
                                     {"trace", lidar_stages.trace},     {"echo", lidar_stages.echo},
                                     {"write", lidar_stages.write}};
  j["lidar_rays_per_second"] = lidar_rays_per_second;
  j["lidar_pulses_per_second"] = lidar_pulses_per_second;
  j["camera_rays"] = camera_rays;
  j["camera_seconds"] = camera_seconds;
  j["load_seconds"] = load_seconds;
  j["write_seconds"] = write_seconds;
  j["wall_seconds"] = wall_seconds;
  j["warnings"] = warnings;
  return j.dump(2) + "\n";
}

namespace {

SimulateResult simulateUnguarded(const SimulateOptions& o) {
  const auto t_start = Clock::now();
  auto progress = [&](const char* stage, double f) {
    if (o.progress) o.progress(stage, f);
  };
  SimulateResult res;
  res.capture_dir = o.output_dir;
  res.lidar_model = o.lidar_model;

  progress("load", 0.0);
  SceneLoadOptions so;
  so.rig_yaml = o.rig_yaml;
  so.require_rig = true;
  const Scene scene = Scene::load(o.scene, so);
  res.warnings = scene.stats().warnings;
  const Rig& rig = scene.rig();
  res.T_camera_lidar = rig.T_camera_lidar();
  res.load_seconds = since(t_start);
  progress("load", 1.0);

  const LidarModel& model = lidarModel(o.lidar_model);
  const auto pattern = ScanPattern::create(model);
  LidarSimOptions lo = o.lidar;
  lo.progress = [&](double f) { progress("lidar", f); };
  res.camera = makeSimulatedCamera(o.camera, rig.camera_yfov);
  // The folder is written whole (atomic_file.hpp): a run killed at any moment leaves the old
  // capture or the new one, never the new cloud beside the old image and ground truth. The points
  // stream into its cloud.pcd as the pulses are simulated (lidar_sink.hpp), in pulse order.
  writeFolderAtomic(o.output_dir, "capture.yaml", [&](const std::filesystem::path& dir) {
    // The camera first, its files written while the LiDAR runs: encoding them (PNG, EXR, and the
    // image-codec module's first load) is serial, and would otherwise leave a core idle after the
    // LiDAR. The LiDAR's points depend on (seed, pulse) only, so sharing the cores changes nothing.
    CameraRenderResult render;
    std::future<void> camera_files;
    if (o.camera.enabled) {
      progress("camera", 0.0);
      render = renderCamera(scene, res.camera, rig.T_world_camera, o.render);
      res.camera_rays = render.primary_rays + render.shadow_rays;
      res.camera_seconds = render.ray_table_seconds + render.render_seconds;
      progress("camera", 1.0);
      camera_files = std::async(std::launch::async, [&render, &dir, &o] {
        CameraRenderFiles files;
        files.image8 = dir / "image.png";
        files.depth = dir / "depth.exr";
        if (o.write_object_id) files.object_id = dir / "object_id.exr";
        writeCameraRender(render, files);
      });
    }
    LidarSimResult lidar;
    std::vector<Eigen::Vector3f> top_xyz;
    std::vector<std::uint8_t> top_labels;
    {
      PcdSink sink(dir / "cloud.pcd", static_cast<std::size_t>(pattern->pulseCount(lo.integration_time_s)),
                   o.output_dir / "cloud.pcd");
      lidar = simulateLidar(SceneRayCaster(scene), model, *pattern, rig.T_world_lidar, lo, &sink);
      sink.finish();
      sink.takeTopView(&top_xyz, &top_labels);
    }
    if (lidar.points == 0) {
      // Nothing to calibrate with: say so instead of writing a capture without points.
      throw Error(o.scene, "the LiDAR saw nothing: 0 points from " + std::to_string(lidar.pulses) + " pulses (" +
                               std::to_string(lidar.pulses_no_echo) +
                               " without an echo); is anything of the scene within " +
                               formatValue(model.min_range_m) + "-" + formatValue(model.max_range_m) +
                               " m in front of the lidar node?");
    }
    res.points = lidar.points;
    res.lidar_stages = lidar.stages;
    res.label_counts = lidar.label_counts;
    res.pulses = lidar.pulses;
    res.pulses_no_echo = lidar.pulses_no_echo;
    res.rays_traced = lidar.rays_traced;
    res.pulses_refined = lidar.pulses_refined;
    res.pulses_refined_settled = lidar.pulses_refined_settled;
    res.edge_rays_traced = lidar.edge_rays_traced;
    res.lidar_seconds = lidar.wall_s;
    res.lidar_rays_per_second = lidar.rays_per_second;
    res.lidar_pulses_per_second = lidar.pulses_per_second;

    progress("write", 0.0);
    const auto t_write = Clock::now();
    writeImage8(dir / "top_view.png", renderTopView(top_xyz, top_labels));
    progress("write", 0.5);
    if (camera_files.valid()) camera_files.get();  // rethrows the writer's error
    writeCameraYaml(dir / "camera.yaml", res.camera);
    Extrinsic gt;
    gt.T_camera_lidar = res.T_camera_lidar;
    writeExtrinsicFile(dir / "ground_truth.yaml", gt);
    writeTextAtomic(dir / "config.json", configJson(o, model, res.camera, lidar).dump(2) + "\n");
    CaptureManifest m;
    m.dir = dir;
    m.lidar_model = model.name;
    m.cloud = "cloud.pcd";
    if (o.camera.enabled) m.image = "image.png";
    m.camera = "camera.yaml";
    m.ground_truth = std::filesystem::path("ground_truth.yaml");
    m.integration_time_s = o.lidar.integration_time_s;
    writeCaptureManifest(m);
    res.write_seconds = since(t_write);
    res.wall_seconds = since(t_start);
    writeTextAtomic(dir / "simulation.json", res.toJson());
    if (o.extra_files) o.extra_files(dir);
  });
  progress("write", 1.0);
  return res;
}

}  // namespace

SimulateResult simulateCapture(const SimulateOptions& o) {
  o.check();
  try {
    return simulateUnguarded(o);
  } catch (const std::bad_alloc&) {
    const LidarModel& m = lidarModel(o.lidar_model);
    throw Error(o.scene, "not enough memory for this simulation (" +
                             formatValue(o.lidar.integration_time_s * m.points_per_second) + " pulses, a " +
                             std::to_string(o.camera.width) + " x " + std::to_string(o.camera.height) +
                             " image): shorten --time or shrink the image");
  }
}

}  // namespace mfcalib::sim
