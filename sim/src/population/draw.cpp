// drawMember: one seed -> one member, each attribute from its own stream (scene_population.hpp lists
// the distributions). Also the options' check, the integration policies and seedFromString.
#include <algorithm>
#include <cmath>

#include "mfcalib/core/error.hpp"
#include "mfcalib/core/lidar_model.hpp"
#include "mfcalib/sim/scene_population.hpp"
#include "scene_generator/internal.hpp"

namespace mfcalib::sim {

const std::array<std::array<int, 2>, 8> kImageSizes = {{{640, 480},
                                                        {752, 480},
                                                        {1024, 768},
                                                        {1280, 720},
                                                        {1280, 1024},
                                                        {1440, 1080},
                                                        {1920, 1080},
                                                        {1920, 1200}}};

std::uint64_t seedFromString(const std::string& text) {
  std::uint64_t z = gen::hashString(text);  // FNV-1a
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;  // splitmix64's finaliser spreads FNV's weak low bits
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  z ^= z >> 31;
  return isTuningSeed(z) ? z + kTuningSeedLast : z;
}

std::string integrationPolicyName(IntegrationPolicy p) {
  switch (p) {
    case IntegrationPolicy::kFixed: return "fixed";
    case IntegrationPolicy::kRange: return "range";
    case IntegrationPolicy::kDefault: break;
  }
  return "default";
}

IntegrationPolicy parseIntegrationPolicy(const std::string& name) {
  for (IntegrationPolicy p : {IntegrationPolicy::kDefault, IntegrationPolicy::kFixed, IntegrationPolicy::kRange})
    if (integrationPolicyName(p) == name) return p;
  throw Error("population: unknown integration policy '" + name + "' (default, fixed, range)", ExitCode::kUsage);
}

std::vector<std::string> PopulationOptions::effectiveKinds() const {
  if (!kinds.empty()) return kinds;
  std::vector<std::string> k;
  for (const SceneKindInfo& info : sceneKinds())
    if (!info.hopeless) k.push_back(info.name);
  return k;
}

std::vector<std::string> PopulationOptions::effectiveModels() const {
  return lidar_models.empty() ? lidarModelNames() : lidar_models;
}

void PopulationOptions::check() const {
  auto fail = [](const std::string& what) { throw Error("population: " + what); };
  for (const std::string& k : kinds) sceneKind(k);  // throws for unknown kinds
  for (const std::string& m : lidar_models) lidarModel(m);
  for (const std::string& d : distortion_models) parseDistortionModel(d);
  if (distortion_models.empty()) fail("distortion_models must name at least one model");
  auto positive = [&](double v, const char* name) {
    if (!(v > 0.0) || !std::isfinite(v)) fail(std::string(name) + " must be positive");
  };
  positive(livox_integration_s, "livox_integration_s");
  positive(fixed_integration_s, "fixed_integration_s");
  positive(integration_min_s, "integration_min_s");
  if (!(integration_max_s >= integration_min_s)) fail("integration_max_s must be >= integration_min_s");
  if (!(height_offset_min_m <= height_offset_max_m) || height_offset_min_m < -0.5 || height_offset_max_m > 0.5)
    fail("height offsets must satisfy -0.5 <= min <= max <= 0.5 m (the kinds' free space assumes it)");
  if (!(max_tilt_offset_deg >= 0.0 && max_tilt_offset_deg <= 15.0)) fail("max_tilt_offset_deg must be in [0, 15]");
  if (!(baseline_min_m > 0.0 && baseline_max_m >= baseline_min_m && baseline_max_m <= 3.0))
    fail("baselines must satisfy 0 < min <= max <= 3 m");
  if (!(max_mount_rotation_deg >= 0.0 && max_mount_rotation_deg <= 45.0)) fail("max_mount_rotation_deg must be in [0, 45]");
  if (!(hfov_min_deg >= 10.0 && hfov_max_deg >= hfov_min_deg && hfov_max_deg <= 150.0))
    fail("horizontal fields of view must satisfy 10 <= min <= max <= 150 degrees");
  if (!(image_scale >= 0.1 && image_scale <= 2.0)) fail("image_scale must be in [0.1, 2]");
  if (!(exposure_min > 0.0 && exposure_max >= exposure_min && exposure_max <= 10.0))
    fail("exposures must satisfy 0 < min <= max <= 10");
  if (texture_size < 64 || texture_size > 1024) fail("texture_size must be in [64, 1024]");
}

namespace {

double logUniform(gen::Rng& r, double lo, double hi) { return lo * std::exp(r.uniform() * std::log(hi / lo)); }

Eigen::Vector3d onSphere(gen::Rng& r) {
  for (;;) {  // rejection from the cube: isotropic, and identical on every platform
    const Eigen::Vector3d p(r.uniform(-1, 1), r.uniform(-1, 1), r.uniform(-1, 1));
    const double n2 = p.squaredNorm();
    if (n2 <= 1.0 && n2 > 1e-6) return p / std::sqrt(n2);
  }
}

template <typename T>
const T& pickOne(gen::Rng& r, const std::vector<T>& v) {
  return v[static_cast<size_t>(r.integer(0, static_cast<int>(v.size()) - 1))];
}

double integrationFor(const PopulationOptions& o, const LidarModel& model, gen::Rng& r) {
  const bool spinning = model.kind == LidarModel::Kind::kSpinning;
  const double sweep = spinning ? 1.0 / model.rotation_hz : 0.0;
  switch (o.integration) {
    case IntegrationPolicy::kFixed: return o.fixed_integration_s;
    case IntegrationPolicy::kRange: {
      const double t = logUniform(r, o.integration_min_s, o.integration_max_s);
      return spinning ? std::max(1.0, std::round(t / sweep)) * sweep : t;
    }
    case IntegrationPolicy::kDefault: break;
  }
  return spinning ? sweep : o.livox_integration_s;
}

}  // namespace

PopulationMember drawMember(const PopulationOptions& o, std::uint64_t seed) {
  o.check();
  auto stream = [seed](const char* what) { return gen::Rng(seed, gen::hashString(std::string("population/") + what)); };
  PopulationMember m;
  m.seed = seed;
  gen::Rng kind_rng = stream("kind");
  m.scene.kind = pickOne(kind_rng, o.effectiveKinds());
  gen::Rng scene_rng = stream("scene");
  m.scene.seed = scene_rng.next() >> 33;  // the generator takes 31-bit seeds
  m.scene.size = scene_rng.uniform(0.8, 1.25);
  m.scene.texture_size = o.texture_size;
  m.scene.vary = true;
  const SceneKindInfo& kind = sceneKind(m.scene.kind);

  GeneratorRig& rig = m.scene.rig;
  gen::Rng rig_rng = stream("rig");
  rig.height_offset_m = rig_rng.uniform(o.height_offset_min_m, o.height_offset_max_m);
  rig.tilt_offset_deg = rig_rng.uniform(-o.max_tilt_offset_deg, o.max_tilt_offset_deg);
  gen::Rng base_rng = stream("baseline");
  const double length = logUniform(base_rng, o.baseline_min_m, o.baseline_max_m);
  Eigen::Vector3d dir = onSphere(base_rng);
  dir.x() *= 0.3;
  Eigen::Vector3d b = length * dir.normalized();
  const double h = rig.height_offset_m;
  b.x() = std::clamp(b.x(), -kind.max_camera_back_m, kind.max_camera_forward_m);
  b.y() = std::clamp(b.y(), -kind.max_camera_lateral_m, kind.max_camera_lateral_m);
  b.z() = std::clamp(b.z(), -(kind.max_camera_down_m - std::max(0.0, -h)), kind.max_camera_up_m - std::max(0.0, h));
  rig.camera_in_lidar_m = b;
  gen::Rng mount_rng = stream("mount");
  const Eigen::Vector3d axis = onSphere(mount_rng);
  rig.mount_rotation_deg = mount_rng.uniform(0.0, o.max_mount_rotation_deg) * axis;

  gen::Rng cam_rng = stream("camera");
  const auto& size = kImageSizes[static_cast<size_t>(cam_rng.integer(0, static_cast<int>(kImageSizes.size()) - 1))];
  rig.image_width = 2 * std::max(8, static_cast<int>(std::lround(0.5 * size[0] * o.image_scale)));
  rig.image_height = 2 * std::max(8, static_cast<int>(std::lround(0.5 * size[1] * o.image_scale)));
  m.hfov_deg = cam_rng.uniform(o.hfov_min_deg, o.hfov_max_deg);
  m.distortion = pickOne(cam_rng, o.distortion_models);
  std::array<double, 6> draws{};
  for (double& d : draws) d = cam_rng.uniform();
  const CameraModel lens = populationLens(m.distortion, rig.image_width, rig.image_height, m.hfov_deg, draws);
  m.focal_px = lens.fx;
  m.coefficients = lens.distortion;
  rig.camera_fx = 0.5 * rig.image_width / std::tan(0.5 * m.hfov_deg * M_PI / 180.0);

  gen::Rng exp_rng = stream("exposure");
  m.exposure = logUniform(exp_rng, o.exposure_min, o.exposure_max) * kind.exposure_scale;
  m.full_well_e = logUniform(exp_rng, 4000.0, 40000.0);
  m.read_noise_e = exp_rng.uniform(2.0, 20.0);

  gen::Rng lidar_rng = stream("lidar");
  m.lidar_model = pickOne(lidar_rng, o.effectiveModels());
  m.integration_time_s = integrationFor(o, lidarModel(m.lidar_model), lidar_rng);
  gen::Rng cap_rng = stream("capture");
  m.capture_seed = 1 + cap_rng.next() % 0x7ffffffeull;
  m.scene.check();
  return m;
}

}  // namespace mfcalib::sim
