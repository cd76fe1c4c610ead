// vegetation: a park edge. Trees and bushes are leaf-card clusters (foliage.cpp), so a LiDAR
// footprint on them mixes leaves, branches and what lies behind (bleeding, several echoes): clutter
// with no calibration edge. The usable edges are the silhouettes of a fence (posts and rails), tree
// trunks, bins, barrels and crates in front of that clutter, a few creases on crates and a shed, and
// the borders of a gravel path.
#include <algorithm>
#include <cmath>

#include "scene_generator/internal.hpp"

namespace mfcalib::sim::gen {

void buildVegetation(SceneBuilder& b, Rng& rng, double size, int n) {
  Vary& v = b.vary();
  const int grass_tex = b.addTexture(grassTexture(rng, n));
  const int grass = b.addMaterial("grass", {1, 1, 1}, grass_tex, v.logPick(0.25, 0.10, 0.40));
  b.quad("grass", at(-60, 0, 80), Eigen::Vector3d(120, 0, 0), Eigen::Vector3d(0, 0, 83), grass, 3.0);
  const double gl = b.luma(grass);
  const int fol_tex = b.addTexture(foliageTexture(rng, n));
  const int leaves = b.addMaterial("leaves", {1, 1, 1}, fol_tex, v.logPick(0.30, 0.10, 0.50));
  const int bark = b.addMaterial("bark", {0.32, 0.24, 0.17}, -1, v.pick(0.20, 0.08, 0.35));
  const int wood = b.addMaterial("fence_wood", {0.55, 0.42, 0.28}, -1, v.pick(0.35, 0.15, 0.60));
  const int plastic = b.addMaterial("bin_plastic", {0.15, 0.35, 0.18}, -1, v.pick(0.15, 0.05, 0.40));
  const int metal = b.addMaterial("barrel_metal", {0.60, 0.30, 0.12}, -1, v.pick(0.30, 0.15, 0.55));
  const int crate = b.addMaterial("crate", {0.62, 0.50, 0.34}, -1, v.pick(0.45, 0.25, 0.65));

  // A gravel path winding away from the rig: its borders are the scene's long texture edges.
  if (rng.chance(0.7)) {
    const int gravel_tex = b.addTexture(plasterTexture(rng, n));
    const int gravel = b.addMaterial("gravel", {0.78, 0.74, 0.66}, gravel_tex, v.pick(0.40, 0.25, 0.60));
    double x = rng.uniform(-1.5, 1.5), f = 3.0;
    const double drift = rng.uniform(-0.25, 0.25), width = rng.uniform(1.2, 2.0);
    for (int i = 0; i < 4; ++i) {
      const double x1 = x + drift * 5.0 + rng.uniform(-0.5, 0.5), f1 = f + 5.0;
      b.groundLine("path", x, f, x1, f1, width, gravel, gl);
      x = x1;
      f = f1;
    }
  }
  // A fence across the view: posts every 2-2.5 m and two rails, turned up to 25 degrees.
  const double ff = rng.uniform(8.0, 13.0) * size, turn = rng.uniform(-0.45, 0.45);
  const double ph = rng.uniform(1.0, 1.4), spacing = rng.uniform(2.0, 2.5);
  const bool round_posts = rng.chance(0.5);
  const Eigen::Vector3d along(std::cos(turn), 0, std::sin(turn));
  const Eigen::Vector3d start = at(-0.8 * ff, 0, ff) - 0.8 * ff * std::tan(turn) * Eigen::Vector3d(0, 0, 1);
  const double length = 1.6 * ff / std::cos(turn);
  for (double s = 0; s <= length; s += spacing) {
    const Eigen::Vector3d p = start + s * along;
    if (round_posts) b.cylinder("fence_post", p, p + Eigen::Vector3d(0, ph, 0), 0.05, wood, 12);
    else b.box("fence_post", p + Eigen::Vector3d(0, ph / 2, 0), {0.05, ph / 2, 0.05}, wood, -turn);
  }
  for (double y : {0.35 * ph, 0.85 * ph})
    b.box("fence_rail", start + 0.5 * length * along + Eigen::Vector3d(0, y, 0), {0.5 * length, 0.03, 0.015}, wood, -turn);

  // Trees: trunks and crowns, behind and beside the fence.
  const int trees = rng.integer(3, 6);
  for (int i = 0; i < trees; ++i) {
    const double f = rng.uniform(ff + 2.0, 24.0), x = rng.uniform(-0.6, 0.6) * f;
    const double trunk = rng.uniform(2.0, 3.5), r = rng.uniform(0.12, 0.3);
    b.cylinder("tree_trunk", at(x, 0, f), at(x, trunk + 0.5, f), r, bark, 14);
    const Eigen::Vector3d radii(rng.uniform(1.5, 2.8), rng.uniform(1.5, 3.0), rng.uniform(1.5, 2.8));
    b.foliage("tree_crown", at(x, trunk + radii.y(), f), radii, rng.integer(500, 900), rng.uniform(0.15, 0.3), leaves, rng);
  }
  // Bushes: low clusters on the ground, some in front of the fence.
  const int bushes = rng.integer(3, 7);
  for (int i = 0; i < bushes; ++i) {
    const double f = rng.uniform(4.5, 20.0), x = rng.uniform(-0.6, 0.6) * f;
    const Eigen::Vector3d radii(rng.uniform(0.5, 1.2), rng.uniform(0.4, 0.9), rng.uniform(0.5, 1.2));
    b.foliage("bush", at(x, 0.8 * radii.y(), f), radii, rng.integer(150, 300), rng.uniform(0.1, 0.2), leaves, rng);
  }
  // Clutter: bins, barrels, stacked crates, a bench, sometimes a shed.
  const int items = rng.integer(3, 6);
  for (int i = 0; i < items; ++i) {
    const double f = rng.uniform(4.0, ff - 0.8), x = rng.uniform(-0.5, 0.5) * f, yaw = rng.uniform(-0.8, 0.8);
    switch (rng.integer(0, 3)) {
      case 0: b.box("bin", at(x, 0.5, f), {0.3, 0.5, 0.35}, plastic, yaw); break;
      case 1: b.cylinder("barrel", at(x, 0, f), at(x, 0.9, f), 0.3, metal, 16); break;
      case 2: {
        const double s = rng.uniform(0.25, 0.4);
        b.box("crate", at(x, s, f), {s, s, s}, crate, yaw);
        if (rng.chance(0.5)) b.box("crate", at(x, 2.0 * s + 0.7 * s, f), {0.7 * s, 0.7 * s, 0.7 * s}, crate, yaw + 0.4);
        break;
      }
      default:
        b.box("bench_seat", at(x, 0.45, f), {0.9, 0.03, 0.22}, wood, yaw);
        b.box("bench_back", at(x, 0.75, f) + 0.2 * Eigen::Vector3d(std::sin(yaw), 0, std::cos(yaw)), {0.9, 0.15, 0.02},
              wood, yaw);
    }
  }
  if (rng.chance(0.5)) {
    const double f = rng.uniform(ff + 3.0, 20.0), x = (rng.chance(0.5) ? 1 : -1) * rng.uniform(0.2, 0.45) * f;
    b.box("shed", at(x, 1.1, f), {1.3, 1.1, 1.0}, crate, rng.uniform(-0.9, 0.9));
  }
  placeRig(&b.scene(), at(rng.uniform(-1.0, 1.0), 1.5, 0.0), -rng.uniform(2.0, 5.0), rng.uniform(-5.0, 5.0));
}

}  // namespace mfcalib::sim::gen
