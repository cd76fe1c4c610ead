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

const std::vector<KindEntry>& table() {
  static const std::vector<KindEntry> t = {
      {{"office", "indoor office: walls, desks, cabinets, shelves, boxes and a pillar (3-10 m)",
        "plane-plane (depth-continuous) creases dominate"}, gen::buildOffice},
      {{"corridor", "indoor corridor with flush doors, posters, floor tape and a target on the end wall",
        "intensity edges on planes dominate; few creases"}, gen::buildCorridor},
      {{"lab", "indoor lab: bright chair legs, tripods, pipes and racks in front of dark walls",
        "depth-discontinuous edges dominate; bright foregrounds inflate strongly"}, gen::buildLab},
      {{"facade", "outdoor building facade with windows, a cornice, columns and a canopy (8-25 m)",
        "balanced: creases, silhouettes and window texture"}, gen::buildFacade},
      {{"street", "outdoor street: lane lines, crosswalk, kerbs, lamp and sign poles, retroreflective signs",
        "texture (paint) and pole silhouettes; few planes meeting"}, gen::buildStreet},
      {{"open", "outdoor open area: sparse poles, painted ground markings, a few small boxes",
        "creases nearly absent; texture and silhouette edges only"}, gen::buildOpen},
      {{"degenerate", "a bare wall with only parallel (vertical) painted stripes: calibration must fail",
        "edges in one direction only: fewer than 6 constrained degrees of freedom"}, gen::buildDegenerate},
      {{"beam", "bright low boards on the ground in front of a dark far wall (beam-bias study)",
        "the only depth-discontinuous edges are horizontal upper edges (across the wide beam axis)"},
       gen::buildBeam},
  };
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
