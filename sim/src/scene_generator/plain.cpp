// Two indoor kinds with little to see.
//  low_texture: a plain hall. No texture anywhere, so the only edges are where planes meet or end
//    (the hall's corners, a few large blocks, a column, a platform): few edges, in at least three
//    directions, so the extrinsic is still constrained in principle.
//  low_contrast: a dim grey storeroom. Panels, notices, shelves and boxes differ from the walls by
//    small luminance steps (0.10-0.18 in sRGB luma: some below what the edge analysis counts) and
//    small reflectivity steps (up to 15 %), and the camera exposes dimly
//    (SceneKindInfo::exposure_scale), so every edge is weak in both sensors.
// Both: the rig stands 1.3 m high, turned towards a back corner as in the office.
#include <algorithm>
#include <cmath>

#include "scene_generator/internal.hpp"

namespace mfcalib::sim::gen {
namespace {

const Eigen::Vector3d kRight(1, 0, 0), kDown(0, -1, 0);

/// The rig's placement in a W x D room, turned towards one back corner, and a helper that puts a
/// point f ahead and x to the right of the view axis, kept 0.7 m inside the walls.
struct CornerView {
  double W, D, yaw, side;
  Eigen::Vector3d rig;
  Eigen::Vector3d ground(double x, double f) const {
    const Eigen::Vector3d fwd(-std::sin(yaw), 0, -std::cos(yaw)), right(std::cos(yaw), 0, -std::sin(yaw));
    Eigen::Vector3d p = rig + f * fwd + x * right;
    p.x() = std::clamp(p.x(), -W / 2 + 0.7, W / 2 - 0.7);
    p.z() = std::clamp(p.z(), -D + 0.7, 0.0);
    p.y() = 0.0;
    return p;
  }
};

CornerView cornerView(Rng& rng, double W, double D) {
  CornerView v{W, D, 0.0, rng.chance(0.5) ? 1.0 : -1.0, Eigen::Vector3d::Zero()};
  v.yaw = -v.side * rng.uniform(12.0, 20.0) * M_PI / 180.0;
  v.rig = at(-v.side * 0.8, 1.3, 0.0);
  return v;
}

}  // namespace

void buildLowTexture(SceneBuilder& b, Rng& rng, double size, int /*n*/) {
  Vary& v = b.vary();
  const double W = rng.uniform(8.5, 11.0) * size, D = std::min(9.6, rng.uniform(7.5, 9.0) * size);
  const double H = rng.uniform(3.2, 4.5);
  // No textures: the camera sees these surfaces only through their shading.
  const int floor = b.addMaterial("floor_plain", {0.62, 0.62, 0.60}, -1, v.pick(0.35, 0.15, 0.50));
  const int walls = b.addMaterial("wall_plain", {0.88, 0.87, 0.83}, -1, v.pick(0.65, 0.40, 0.85));
  const int ceiling = b.addMaterial("ceiling_plain", {0.92, 0.92, 0.90}, -1, v.pick(0.75, 0.50, 0.90));
  const int block = b.addMaterial("block_plain", {0.80, 0.80, 0.78}, -1, v.pick(0.55, 0.30, 0.80));
  b.room("hall", at(-W / 2, 0, D), at(W / 2, H, -1.0), floor, walls, ceiling, 0.0);
  const CornerView cv = cornerView(rng, W, D);
  // Two or three large blocks turned 20-45 degrees: two vertical faces of each at a good angle.
  const int blocks = rng.integer(2, 3);
  for (int i = 0; i < blocks; ++i) {
    const double f = 3.8 + i * (D - 5.0) / blocks + rng.uniform(0.0, 0.8);
    const Eigen::Vector3d c = cv.ground(rng.uniform(-0.45, 0.45) * f, f);
    const double w = rng.uniform(1.0, 2.2), h = rng.uniform(0.9, 2.0), d = rng.uniform(0.7, 1.4);
    b.box("block", c + Eigen::Vector3d(0, h / 2, 0), {w / 2, h / 2, d / 2}, block,
          (rng.chance(0.5) ? 1 : -1) * rng.uniform(0.35, 0.8));
  }
  if (rng.chance(0.7)) {  // a column turned 45 degrees
    const double f = rng.uniform(5.0, D - 1.5);
    b.box("column", cv.ground(rng.uniform(-0.35, 0.35) * f, f) + Eigen::Vector3d(0, H / 2, 0), {0.35, H / 2, 0.35}, walls,
          M_PI / 4 + rng.uniform(-0.15, 0.15));
  }
  if (rng.chance(0.5)) {  // a low platform along the back wall
    const double w = rng.uniform(0.3, 0.5) * W, x = cv.side * rng.uniform(0.0, 0.2) * W;
    b.boxMinMax("platform", at(x - w / 2, 0, D), at(x + w / 2, rng.uniform(0.3, 0.5), D - rng.uniform(0.8, 1.4)), block);
  }
  placeRig(&b.scene(), cv.rig, 0.0, cv.yaw * 180.0 / M_PI);
}

void buildLowContrast(SceneBuilder& b, Rng& rng, double size, int n) {
  Vary& v = b.vary();
  const double W = rng.uniform(7.0, 9.0) * size, D = std::min(9.6, rng.uniform(7.0, 8.5) * size);
  const double H = rng.uniform(2.7, 3.2);
  const double grey = rng.uniform(0.45, 0.60);  // sRGB: every surface is close to this
  const double refl = v.pick(0.40, 0.30, 0.50);
  const int plaster = b.addTexture(plasterTexture(rng, n));
  const int walls = b.addMaterial("wall_grey", {grey, grey, 0.98 * grey}, plaster, refl);
  const int floor = b.addMaterial("floor_grey", {grey - 0.05, grey - 0.05, grey - 0.05}, plaster, 0.9 * refl);
  const int ceiling = b.addMaterial("ceiling_grey", {grey + 0.05, grey + 0.05, grey + 0.05}, plaster, 1.1 * refl);
  b.room("store", at(-W / 2, 0, D), at(W / 2, H, -1.0), floor, walls, ceiling, 0.6);
  const double wl = b.luma(walls);
  const CornerView cv = cornerView(rng, W, D);
  auto step = [&]() { return (rng.chance(0.5) ? 1.0 : -1.0) * rng.uniform(0.10, 0.18); };
  auto near = [&]() { return refl * rng.uniform(0.85, 1.15); };  // reflectivity steps up to 15 %
  // Along the back wall and the side wall the rig looks at, side by side (never overlapping, so no
  // two decals fight for one surface): notice boards (grey-on-grey shapes on a ground one step off
  // the wall) and plain panels (doors, cupboard fronts) one step off the wall.
  auto notice = [&]() {
    const double g = std::clamp(wl + step(), 0.05, 0.95);
    return b.addMaterial("notice", {1, 1, 1}, b.addTexture(toneTexture(rng, n, g, rng.uniform(0.10, 0.18))), near());
  };
  auto panel = [&]() {
    const double g = std::clamp(wl + step(), 0.05, 0.95);
    return b.addMaterial("panel", {g, g, g}, -1, near());
  };
  for (double x = -0.45 * W + rng.uniform(0.0, 0.8); x < 0.4 * W;) {
    if (rng.chance(0.5)) {
      const double w = rng.uniform(0.8, 1.6);
      b.decalAt("notice", at(x + w / 2, rng.uniform(1.3, 1.8), D), kRight, kDown, w, w * rng.uniform(0.6, 0.9), notice(), wl);
      x += w + rng.uniform(0.3, 0.9);
    } else {
      const double w = rng.uniform(0.9, 1.3);
      b.decalAt("panel", at(x + w / 2, 1.05, D), kRight, kDown, w, 2.1, panel(), wl, false);
      x += w + rng.uniform(0.3, 0.9);
    }
  }
  const Eigen::Vector3d side_right = cv.side > 0 ? Eigen::Vector3d(0, 0, 1) : Eigen::Vector3d(0, 0, -1);
  for (double f = D - rng.uniform(0.8, 1.5); f > 2.5;) {
    const double w = rng.uniform(0.8, 1.4);
    b.decalAt("notice", at(cv.side * W / 2, rng.uniform(1.3, 1.8), f - w / 2), side_right, kDown, w,
              w * rng.uniform(0.6, 0.9), notice(), wl);
    f -= w + rng.uniform(0.6, 1.5);
  }
  // Shelves and boxes in the walls' grey: their creases show only through shading.
  const int shelf = b.addMaterial("shelf_grey", {grey + 0.04, grey + 0.04, grey + 0.04}, -1, near());
  for (int i = 0; i < 2; ++i) {
    const double w = rng.uniform(1.0, 1.8), x = cv.side * (0.15 + 0.25 * i) * W * rng.uniform(0.9, 1.1);
    b.boxMinMax("shelf", at(x - w / 2, 0, D - 0.01), at(x + w / 2, rng.uniform(1.6, 2.2), D - 0.5), shelf);
  }
  const int boxes = rng.integer(3, 5);
  for (int i = 0; i < boxes; ++i) {
    const double f = rng.uniform(3.5, D - 1.5), s = rng.uniform(0.3, 0.5);
    const double g = grey + rng.uniform(-0.06, 0.06);
    const int mat = b.addMaterial("box_grey", {g, g, g}, -1, near());
    b.box("box", cv.ground(rng.uniform(-0.45, 0.45) * f, f) + Eigen::Vector3d(0, s, 0), {s, s, s}, mat,
          rng.uniform(0.3, 1.2));
  }
  placeRig(&b.scene(), cv.rig, 0.0, cv.yaw * 180.0 / M_PI);
}

}  // namespace mfcalib::sim::gen
