// The table of scene kinds and generateScene(): options check, the per-kind random stream, dispatch.
#include <cmath>

#include "mfcalib/core/error.hpp"
#include "scene_generator/internal.hpp"

namespace mfcalib::sim {

namespace {
using BuildFn = void (*)(gen::SceneBuilder&, gen::Rng&, double, int);
struct KindEntry {
  SceneKindInfo info;
  BuildFn build;
};

/// Free space of an indoor kind's rig (1.3 m high, 1 m in front of the near wall): `up_m` below
/// its lowest ceiling, `lateral_m` from its nearest side wall.
SceneKindInfo indoor(SceneKindInfo k, double lateral_m, double up_m) {
  k.max_camera_lateral_m = lateral_m;
  k.max_camera_up_m = up_m;
  k.max_camera_down_m = 1.0;
  k.max_camera_back_m = 0.6;
  return k;
}
SceneKindInfo bundled(SceneKindInfo k) {
  k.bundled = true;
  return k;
}

const std::vector<KindEntry>& table() {
  static const std::vector<KindEntry> t = [] {
    std::vector<KindEntry> v = {
        {bundled(indoor({"office", "indoor office: walls, desks, cabinets, shelves, boxes and a pillar (3-10 m)",
                         "plane-plane (depth-continuous) creases dominate"},
                        1.5, 1.15)),
         gen::buildOffice},
        {bundled(indoor({"corridor", "indoor corridor with flush doors, posters, floor tape and a target on the end wall",
                         "intensity edges on planes dominate; few creases"},
                        0.7, 1.05)),
         gen::buildCorridor},
        {bundled(indoor({"lab", "indoor lab: bright chair legs, tripods, pipes and racks in front of dark walls",
                         "depth-discontinuous edges dominate; bright foregrounds inflate strongly"},
                        1.5, 1.35)),
         gen::buildLab},
        {bundled({"facade", "outdoor building facade with windows, a cornice, columns and a canopy (8-25 m)",
                  "balanced: creases, silhouettes and window texture"}),
         gen::buildFacade},
        {bundled({"street", "outdoor street: lane lines, crosswalk, kerbs, lamp and sign poles, retroreflective signs",
                  "texture (paint) and pole silhouettes; few planes meeting"}),
         gen::buildStreet},
        {bundled({"open", "outdoor open area: sparse poles, painted ground markings, a few small boxes",
                  "creases nearly absent; texture and silhouette edges only"}),
         gen::buildOpen},
        {bundled({"degenerate", "a bare wall with only parallel (vertical) painted stripes: calibration must fail",
                  "edges in one direction only: fewer than 6 constrained degrees of freedom"}),
         gen::buildDegenerate},
        {bundled({"beam", "bright low boards on the ground in front of a dark far wall (beam-bias study)",
                  "the only depth-discontinuous edges are horizontal upper edges (across the wide beam axis)"}),
         gen::buildBeam},
        {{"lot", "open parking lot on dark asphalt: painted bays, kerbs, far lamp poles, parked cars, a far facade",
          "ground paint dominates, then far pole silhouettes; few creases"},
         gen::buildLot},
        {{"vegetation", "park edge: trees and bushes (leaf clusters: mixed returns), a fence, bins, crates, a path",
          "silhouettes (posts, rails, trunks, clutter) in front of foliage; little texture"},
         gen::buildVegetation},
        {indoor({"low_texture", "plain hall: untextured walls, floor and ceiling, a few large plain blocks",
                 "only the hall's and blocks' creases and silhouettes; no texture edges"},
                1.5, 1.75),
         gen::buildLowTexture},
        {indoor({"low_contrast", "dim grey storeroom: grey-on-grey panels, shelves and boxes of nearly one reflectivity",
                 "texture edges with small luminance and reflectivity steps, seen at a dim exposure"},
                1.5, 1.25),
         gen::buildLowContrast},
    };
    for (auto& e : v) {
      if (e.info.name == "degenerate") e.info.hopeless = true;
      if (e.info.name == "low_contrast") e.info.exposure_scale = 0.35;
    }
    return v;
  }();
  return t;
}
}  // namespace

const std::vector<SceneKindInfo>& sceneKinds() {
  static const std::vector<SceneKindInfo> kinds = [] {
    std::vector<SceneKindInfo> k;
    for (const auto& e : table()) k.push_back(e.info);
    return k;
  }();
  return kinds;
}

const SceneKindInfo& sceneKind(const std::string& name) {
  std::string names;
  for (const auto& e : table()) {
    if (e.info.name == name) return e.info;
    names += (names.empty() ? "" : ", ") + e.info.name;
  }
  throw Error("scene generator: unknown kind '" + name + "' (known: " + names + ")");
}

void GeneratorRig::check() const {
  auto finite = [](const Eigen::Vector3d& v) { return v.allFinite(); };
  if (!(std::abs(height_offset_m) <= 1.0)) throw Error("scene generator: rig height offset must be within 1 m");
  if (!(std::abs(tilt_offset_deg) <= 30.0)) throw Error("scene generator: rig tilt offset must be within 30 degrees");
  if (!finite(camera_in_lidar_m) || camera_in_lidar_m.norm() > 3.0)
    throw Error("scene generator: the camera must sit within 3 m of the LiDAR");
  if (!finite(mount_rotation_deg) || mount_rotation_deg.norm() > 90.0)
    throw Error("scene generator: the camera mounting rotation must be below 90 degrees");
  if (image_width < 16 || image_height < 16 || image_width > 16384 || image_height > 16384)
    throw Error("scene generator: image size must be 16-16384 pixels per side");
  if (!(camera_fx > 0.0) || !std::isfinite(camera_fx)) throw Error("scene generator: camera_fx must be positive");
}

void SceneGeneratorOptions::check() const {
  bool known = false;
  std::string names;
  for (const auto& e : table()) {
    known = known || e.info.name == kind;
    names += (names.empty() ? "" : ", ") + e.info.name;
  }
  if (!known) throw Error("scene generator: unknown kind '" + kind + "' (known: " + names + ")");
  if (!(size >= 0.8 && size <= 1.25))
    throw Error("scene generator: size must be in [0.8, 1.25] (content must stay inside the sensor ranges)");
  if (texture_size < 64 || texture_size > 1024)
    throw Error("scene generator: texture_size must be in [64, 1024] texels");
  if (seed > 0x7fffffffull) throw Error("scene generator: seed must be in [0, 2147483647]");
  rig.check();
}

std::size_t GeneratedScene::triangleCount() const {
  std::size_t n = 0;
  for (const auto& m : meshes) n += m.indices.size() / 3;
  return n;
}

GeneratedScene generateScene(const SceneGeneratorOptions& options) {
  options.check();
  GeneratedScene s;
  s.options = options;
  gen::SceneBuilder builder(&s);
  gen::Rng rng(options.seed, gen::hashString(options.kind));
  for (const auto& e : table())
    if (e.info.name == options.kind) e.build(builder, rng, options.size, options.texture_size);
  if (s.meshes.empty()) throw Error("scene generator: kind '" + options.kind + "' produced no geometry");
  return s;
}

}  // namespace mfcalib::sim
