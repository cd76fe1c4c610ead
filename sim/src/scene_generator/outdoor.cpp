// Outdoor kinds: facade, street, open. Ranges 3-25 m; the rig stands 1.5-1.6 m high, pitched down a
// little where the ground markings carry the calibration. Open sky has no geometry (no returns).
#include <algorithm>
#include <cmath>

#include "scene_generator/internal.hpp"

namespace mfcalib::sim::gen {
namespace {

const Eigen::Vector3d kRight(1, 0, 0), kDown(0, -1, 0), kFar(0, 0, -1), kNear(0, 0, 1);

/// Ground quad from x0..x1, f0..f1 at height y, tiled every tile_m (normal up).
int ground(SceneBuilder& b, const std::string& name, double x0, double x1, double f0, double f1, double y, int mat,
           double tile_m) {
  return b.quad(name, at(x0, y, f1), Eigen::Vector3d(x1 - x0, 0, 0), Eigen::Vector3d(0, 0, f1 - f0), mat, tile_m);
}

/// A painted rectangle on the ground, centred at (x, f), w across (x) by l along (f).
void paint(SceneBuilder& b, const std::string& name, double x, double f, double w, double l, int mat, double ground_luma,
           double y = 0.0) {
  b.decal(name, at(x - w / 2, y, f + l / 2), Eigen::Vector3d(w, 0, 0), Eigen::Vector3d(0, 0, l), mat, ground_luma, false,
          0.005);
}

/// A lamp post with an arm over the road (`dir` = +1 arm to +x).
void lampPost(SceneBuilder& b, double x, double f, double h, double r, double dir, int metal) {
  b.cylinder("lamp_post", at(x, 0, f), at(x, h, f), r, metal, 16);
  b.cylinder("lamp_arm", at(x, h - 0.15, f), at(x + dir * 1.3, h - 0.15, f), r * 0.6, metal, 12);
  b.box("lamp_head", at(x + dir * 1.3, h - 0.22, f), {0.25, 0.06, 0.12}, metal);
}

/// A sign pole with a retroreflective plate: disc (designs 0, 3) or square (1, 2).
void signPost(SceneBuilder& b, double x, double f, double base_y, int sign_mat, int design, int metal) {
  const double h = 2.3;
  b.cylinder("sign_pole", at(x, base_y, f), at(x, base_y + h + 0.3, f), 0.035, metal, 12);
  const Eigen::Vector3d c = at(x, base_y + h, f - 0.06);  // plate just in front of the pole
  if (design == 0 || design == 3) {
    b.cylinder("sign_disc", c - Eigen::Vector3d(0, 0, 0.02), c, 0.32, sign_mat, 24);
  } else {
    b.box("sign_plate", c - Eigen::Vector3d(0, 0, 0.01), {0.32, 0.32, 0.01}, sign_mat);
  }
}

}  // namespace

void buildFacade(SceneBuilder& b, Rng& rng, double size, int n) {
  Vary& v = b.vary();
  const double F = 13.0 * size * v.pick(1.0, 0.85, 1.3);  // facade distance
  const double xc = rng.uniform(4.0, 6.0) * size;  // where the protruding wing starts
  const double H = rng.uniform(12.0, 15.0);
  const int pave_tex = b.addTexture(floorTileTexture(rng, n, {0.62, 0.60, 0.57}, {0.45, 0.44, 0.42}));
  const int pave = b.addMaterial("paving", {1, 1, 1}, pave_tex, v.pick(0.30, 0.10, 0.45));
  ground(b, "ground", -40, 40, -3, 60, 0.0, pave, 0.5);
  const int plaster = b.addTexture(plasterTexture(rng, n));
  const int wall = b.addMaterial("facade_plaster", {0.90, 0.84, 0.70}, plaster, v.pick(0.60, 0.30, 0.80));
  const int wing = b.addMaterial("wing_plaster", {0.75, 0.78, 0.80}, plaster, v.pick(0.55, 0.30, 0.80));
  const int stone = b.addMaterial("stone", {0.80, 0.80, 0.78}, plaster, v.pick(0.55, 0.30, 0.80));
  b.boxMinMax("building", at(-30, 0, F + 14), at(xc, H, F), wall);
  b.boxMinMax("wing", at(xc, 0, F + 14), at(30, H - 3.0, F - 4.0), wing);
  // Windows on the upper floors of both parts; shop windows and a door on the ground floor.
  const int win_tex = b.addTexture(windowTexture(rng, n));
  const int win = b.addMaterial("window", {1, 1, 1}, win_tex, kFromTexture);
  const double wl = b.luma(wall);
  const double pitch = rng.uniform(2.4, 2.9), x0 = xc - 1.6 - rng.uniform(0, 0.5);
  for (double y = 5.6; y < H - 1.0; y += 3.1)
    for (double x = x0; x > -0.62 * F - 2.0; x -= pitch)
      b.decalAt("window", at(x, y, F), kRight, kDown, 1.3, 1.6, win, wl);
  for (double y = 5.6; y < H - 4.0; y += 3.1)  // wing front
    for (double x = xc + 1.8; x < 0.62 * (F - 4.0) + 2.0; x += pitch)
      b.decalAt("window", at(x, y, F - 4.0), kRight, kDown, 1.3, 1.6, win, b.luma(wing));
  const int door_tex = b.addTexture(doorTexture(rng, n, {0.25, 0.20, 0.18}));
  const int door = b.addMaterial("door", {1, 1, 1}, door_tex, kFromTexture);
  const double door_x = rng.uniform(-2.5, 1.5);
  b.decalAt("entrance", at(door_x, 1.2, F), kRight, kDown, 1.2, 2.4, door, wl);
  for (double x : {door_x - 3.0, door_x + 3.0})
    if (x < xc - 1.4) b.decalAt("shop_window", at(x, 1.6, F), kRight, kDown, 2.4, 2.2, win, wl);
  // Cornice above the ground floor, a canopy on columns in front of the entrance.
  b.boxMinMax("cornice", at(-30, 3.9, F), at(xc, 4.3, F - 0.4), stone);
  const int cols = rng.integer(3, 4);
  const double span = 2.4, cx0 = door_x - span * (cols - 1) / 2.0, cf = F - 2.6;
  for (int i = 0; i < cols; ++i) b.box("column", at(cx0 + i * span, 1.75, cf), {0.22, 1.75, 0.22}, stone);
  b.boxMinMax("canopy", at(cx0 - 0.6, 3.5, F - 0.4), at(cx0 + span * (cols - 1) + 0.6, 3.75, cf - 0.4), stone);
  // Street furniture: a bench and a tree.
  const int wood = b.addMaterial("bench_wood", {0.55, 0.40, 0.25}, plaster, v.pick(0.40, 0.20, 0.60));
  b.box("bench", at(door_x + rng.uniform(3.5, 5.0), 0.225, F - 5.5), {0.9, 0.225, 0.25}, wood);
  const int fol_tex = b.addTexture(foliageTexture(rng, n));
  const int foliage = b.addMaterial("foliage", {1, 1, 1}, fol_tex, v.logPick(kFromTexture, 0.08, 0.30));
  const int bark = b.addMaterial("bark", {0.30, 0.22, 0.16}, -1, v.pick(0.20, 0.08, 0.30));
  const double tx = rng.chance(0.5) ? -5.5 : 3.0, tf = F - 6.0;
  b.cylinder("tree_trunk", at(tx, 0, tf), at(tx, 2.6, tf), 0.14, bark, 14);
  b.box("tree_crown", at(tx, 3.8, tf), {1.4, 1.3, 1.4}, foliage, rng.uniform(0, 1));
  placeRig(&b.scene(), at(0.0, 1.5, 0.0), 4.0, rng.uniform(-5.0, 5.0));
}

void buildStreet(SceneBuilder& b, Rng& rng, double size, int n) {
  Vary& v = b.vary();
  const double R = v.pick(3.5, 3.0, 5.5);  // half road width: two lanes (to three with variation)
  const int asphalt_tex = b.addTexture(asphaltTexture(rng, n));
  const int asphalt = b.addMaterial("asphalt", {1, 1, 1}, asphalt_tex, v.logPick(kFromTexture, 0.03, 0.15));
  const int pave_tex = b.addTexture(floorTileTexture(rng, n, {0.66, 0.64, 0.60}, {0.50, 0.49, 0.46}));
  const int pave = b.addMaterial("sidewalk", {1, 1, 1}, pave_tex, v.pick(0.30, 0.12, 0.45));
  const int grass_tex = b.addTexture(grassTexture(rng, n));
  const int grass = b.addMaterial("grass", {1, 1, 1}, grass_tex, v.logPick(kFromTexture, 0.10, 0.40));
  const double Lf = 60.0;
  ground(b, "road", -R, R, -3, Lf, 0.0, asphalt, 2.0);
  const double sw = 4.0 * size;
  for (double s : {-1.0, 1.0}) {
    b.boxMinMax("sidewalk", at(s * R, 0, Lf), at(s * (R + sw), 0.15, -3), pave, 0.5);
    ground(b, "verge", s > 0 ? R + sw : -40, s > 0 ? 40 : -R - sw, -3, Lf, 0.15, grass, 3.0);
  }
  // Paint: edge lines, a dashed centre line, a crosswalk with a stop line.
  const int white = b.addMaterial("road_paint", {0.92, 0.92, 0.90}, -1, v.pick(0.65, 0.35, 0.85));
  const double al = b.luma(asphalt);
  for (double s : {-1.0, 1.0}) paint(b, "edge_line", s * (R - 0.3), Lf / 2, 0.15, Lf - 6, white, al);
  const double fc = rng.uniform(8.0, 12.0) * size;  // near edge of the crosswalk
  const double phase = rng.uniform(0.0, 6.0);
  for (double f = 2.0 + phase; f < 40.0; f += 9.0)
    if (f + 3.0 < fc - 2.5 || f > fc + 4.0) paint(b, "centre_dash", 0.0, f + 1.5, 0.12, 3.0, white, al);
  for (double x = -R + 0.6; x + 0.5 < R - 0.4; x += 1.0) paint(b, "zebra", x + 0.25, fc + 1.5, 0.5, 3.0, white, al);
  paint(b, "stop_line", -R / 2, fc - 1.5, R - 0.6, 0.3, white, al);
  // Poles: lamp posts on both sides, sign posts, bollards at the crosswalk.
  const int metal = b.addMaterial("pole_metal", {0.45, 0.47, 0.50}, -1, v.pick(0.35, 0.15, 0.60));
  for (double s : {-1.0, 1.0})
    for (double f = rng.uniform(5.0, 9.0); f < 26.0; f += rng.uniform(11.0, 15.0))
      lampPost(b, s * (R + 0.6), f, rng.uniform(5.5, 7.0), 0.08, -s, metal);
  std::vector<int> sign_mats;
  for (int d = 0; d < 4; ++d)
    sign_mats.push_back(b.addMaterial("sign_retro", {1, 1, 1}, b.addTexture(signTexture(n, d)), kFromTexture, true));
  const int signs = rng.integer(2, 3);
  for (int i = 0; i < signs; ++i) {
    const double s = i % 2 ? -1.0 : 1.0, f = rng.uniform(6.0, 20.0);
    const int d = rng.integer(0, 3);
    signPost(b, s * (R + 0.45), f, 0.15, sign_mats[static_cast<size_t>(d)], d, metal);
  }
  const int bollard = b.addMaterial("bollard", {0.85, 0.85, 0.82}, -1, v.pick(0.60, 0.35, 0.85));
  for (double s : {-1.0, 1.0})
    for (double df : {-0.2, 3.2}) b.cylinder("bollard", at(s * (R + 0.3), 0.15, fc + df), at(s * (R + 0.3), 1.05, fc + df),
                                             0.08, bollard, 14);
  // A hedge along one sidewalk (foliage: no crisp texture edges).
  const int fol_tex = b.addTexture(foliageTexture(rng, n));
  const int foliage = b.addMaterial("hedge", {1, 1, 1}, fol_tex, v.logPick(kFromTexture, 0.08, 0.30));
  const double hs = rng.chance(0.5) ? 1.0 : -1.0, hf = rng.uniform(14.0, 18.0);
  b.boxMinMax("hedge", at(hs * (R + sw - 0.9), 0.15, hf + 8.0), at(hs * (R + sw - 0.1), 1.2, hf), foliage, 1.0);
  placeRig(&b.scene(), at(rng.uniform(-1.8, -1.2), 1.6, 0.0), -6.0, rng.uniform(-3.0, 3.0));
}

void buildOpen(SceneBuilder& b, Rng& rng, double size, int n) {
  const int concrete_tex = b.addTexture(plasterTexture(rng, n));
  const Rgb concrete(0.62, 0.62, 0.60);
  Vary& v = b.vary();
  const int ground_mat = b.addMaterial("concrete", concrete, concrete_tex, v.pick(0.25, 0.10, 0.45));
  ground(b, "plaza", -60, 60, -3, 80, 0.0, ground_mat, 4.0);
  const double gl = b.luma(ground_mat);
  const int white = b.addMaterial("paint_white", {0.93, 0.93, 0.90}, -1, v.pick(0.65, 0.35, 0.85));
  const int yellow = b.addMaterial("paint_yellow", {0.95, 0.78, 0.10}, -1, v.pick(0.55, 0.30, 0.75));
  // Parking bays: a row of lines with a back line, slightly rotated as a whole.
  const double pf = rng.uniform(7.0, 9.0) * size, px = rng.uniform(-4.0, -1.0);
  const int bays = rng.integer(4, 6);
  for (int i = 0; i <= bays; ++i) paint(b, "bay_line", px + i * 2.5, pf + 2.5, 0.12, 5.0, white, gl);
  paint(b, "bay_back", px + bays * 1.25, pf + 5.0, bays * 2.5 + 0.12, 0.12, white, gl);
  // A dashed yellow walkway line, diagonal to the view, and a grid of squares.
  const double wf = v.pick(12.0, 9.0, 15.0), wx = v.pick(1.0, -2.0, 2.0), wslope = v.pick(0.9, -0.9, 0.9);
  for (int i = 0; i < 6; ++i) {
    const double f = wf + 2.2 * i, x = wx + wslope * i;
    paint(b, "walk_dash", x, f, 0.15, 1.2, yellow, gl);
  }
  const double gx = rng.uniform(-7.0, -4.0), gf = rng.uniform(14.0, 17.0) * size;
  for (int j = 0; j < 3; ++j)
    for (int i = 0; i < 2; ++i)
      if ((i + j) % 2 == 0) paint(b, "grid_square", gx + i * 1.2, gf + j * 1.2, 1.2, 1.2, white, gl);
  // Arrows (information-style signs painted on the ground) and a checker mat.
  const int arrow_tex = b.addTexture(signTexture(n, 2));
  const int arrow = b.addMaterial("ground_arrow", {1, 1, 1}, arrow_tex, kFromTexture);
  b.decal("arrow", at(v.pick(3.5, -4.0, 4.0), 0, v.pick(10.5, 8.0, 14.0)), Eigen::Vector3d(1.6, 0, 0), Eigen::Vector3d(0, 0, 1.6), arrow, gl, true, 0.005);
  const int checker = b.addTexture(checkerTexture(n, 5, 5, {0.08, 0.08, 0.08}, {0.95, 0.95, 0.95}));
  const int cm = b.addMaterial("checker_mat", {1, 1, 1}, checker, v.pick(0.60, 0.40, 0.80));
  b.decal("checker_mat", at(-1.0, 0, 6.5 + rng.uniform(0, 1.0)), Eigen::Vector3d(1.4, 0, 0), Eigen::Vector3d(0, 0, 1.4), cm,
          gl, true, 0.005);
  // Sparse poles: lamp and flag poles at several ranges.
  const int metal = b.addMaterial("pole_metal", {0.70, 0.71, 0.73}, -1, v.pick(0.55, 0.25, 0.75));
  const int poles = rng.integer(4, 6);
  for (int i = 0; i < poles; ++i) {
    const double f = 6.0 + i * (16.0 / poles) + rng.uniform(0.0, 2.0);
    const double x = (i % 2 ? 1.0 : -1.0) * rng.uniform(0.15, 0.45) * f;
    b.cylinder("pole", at(x, 0, f), at(x, rng.uniform(4.0, 8.0), f), rng.uniform(0.05, 0.10), metal, 16);
  }
  // A few small boxes (crates): the only creases in the scene.
  const int crate_tex = b.addTexture(plasterTexture(rng, n));
  const int crate = b.addMaterial("crate", {0.55, 0.45, 0.30}, crate_tex, v.pick(0.40, 0.20, 0.60));
  for (int i = 0; i < 2; ++i) {
    const double f = rng.uniform(9.0, 18.0), s = rng.uniform(0.25, 0.4);
    b.box("crate", at(rng.uniform(-0.4, 0.4) * f, s, f), {s, s, s}, crate, rng.uniform(0, 1.5));
  }
  placeRig(&b.scene(), at(0.0, 1.6, 0.0), -8.0, rng.uniform(-4.0, 4.0));
}

}  // namespace mfcalib::sim::gen
