// Indoor kinds: office (creases), corridor (texture on planes), lab (thin bright objects).
// Ranges 3-10 m; the rig stands 1.3 m high looking along -z (f = -z ahead). The camera sees about
// |x| < 0.55 f and |y - 1.3| < 0.45 f, so every object is placed inside that cone.
#include <algorithm>
#include <cmath>

#include "scene_generator/internal.hpp"

namespace mfcalib::sim::gen {
namespace {

const Eigen::Vector3d kRight(1, 0, 0), kDown(0, -1, 0), kFar(0, 0, -1), kNear(0, 0, 1);

/// Lateral limit of the camera's view at distance f, with a margin.
double halfView(double f) { return 0.52 * f; }

struct IndoorMaterials {
  int plaster_tex, floor, walls, ceiling, light;
};

IndoorMaterials indoorBase(SceneBuilder& b, Rng& rng, int n, const Rgb& wall_tint, double wall_refl,
                           const Rgb& floor_tile, const Rgb& grout, double floor_refl) {
  IndoorMaterials m{};
  m.plaster_tex = b.addTexture(plasterTexture(rng, n));
  const int tile = b.addTexture(floorTileTexture(rng, n, floor_tile, grout));
  m.floor = b.addMaterial("floor", {1, 1, 1}, tile, floor_refl);
  m.walls = b.addMaterial("wall", wall_tint, m.plaster_tex, wall_refl);
  m.ceiling = b.addMaterial("ceiling", wall_tint, m.plaster_tex, std::min(0.9, wall_refl + 0.1));
  // (floor_refl may be kFromTexture: the tile's own luminance.)
  m.light = b.addMaterial("ceiling_light", {1.0, 1.0, 0.97}, -1, 0.85);
  return m;
}

void ceilingLights(SceneBuilder& b, const IndoorMaterials& m, double x0, double x1, double f0, double f1,
                   double height) {
  for (double f = f0; f <= f1; f += 2.4)
    for (double x = x0; x <= x1 + 1e-9; x += 2.4)
      b.decalAt("light", at(x, height, f), -kRight, kNear, 0.6, 0.6, m.light, b.luma(m.ceiling), false);
}

/// A pedestal desk: top slab, drawer pedestal, side panel, monitor on a stand.
void desk(SceneBuilder& b, Rng& rng, const Eigen::Vector3d& c, double yaw, int wood, int metal, int black) {
  const double w = rng.uniform(1.2, 1.6), d = 0.7;
  const Eigen::Vector3d ex(std::cos(yaw), 0, -std::sin(yaw)), ez(std::sin(yaw), 0, std::cos(yaw));
  b.box("desk_top", c + Eigen::Vector3d(0, 0.74, 0), {w / 2, 0.02, d / 2}, wood, yaw);
  b.box("desk_pedestal", c + (w / 2 - 0.23) * ex + Eigen::Vector3d(0, 0.36, 0), {0.21, 0.36, 0.30}, metal, yaw);
  b.box("desk_panel", c - (w / 2 - 0.02) * ex + Eigen::Vector3d(0, 0.36, 0), {0.02, 0.36, d / 2 - 0.02}, wood, yaw);
  const Eigen::Vector3d mc = c + rng.uniform(-0.2, 0.2) * ex - 0.15 * ez;
  b.box("monitor_stand", mc + Eigen::Vector3d(0, 0.84, 0), {0.03, 0.08, 0.03}, black, yaw);
  b.box("monitor", mc + Eigen::Vector3d(0, 1.08, 0.04), {0.30, 0.19, 0.02}, black, yaw);
}

}  // namespace

void buildOffice(SceneBuilder& b, Rng& rng, double size, int n) {
  // The rig is turned towards one back corner of the room, so two walls, the corner and their
  // floor and ceiling creases are in view; furniture is blocky and turned so that two vertical faces
  // of each block are seen at a good angle (faces seen edge-on give no plane to fit).
  Vary& v = b.vary();
  const double W = 7.5 * size, D = std::min(9.6, 8.4 * size), H = v.pick(2.9, 2.6, 3.4);
  const IndoorMaterials m = indoorBase(b, rng, n, {0.93, 0.91, 0.86}, v.pick(0.70, 0.45, 0.85), {0.62, 0.63, 0.64},
                                       {0.50, 0.50, 0.50}, v.pick(0.35, 0.10, 0.50));
  b.room("office", at(-W / 2, 0, D), at(W / 2, H, -1.0), m.floor, m.walls, m.ceiling, 0.6);
  const double side = rng.chance(0.5) ? 1.0 : -1.0;  // +1: looking towards the right-hand corner
  const double yaw = -side * rng.uniform(14.0, 20.0) * M_PI / 180.0;
  const Eigen::Vector3d rig = at(-side * 0.8, 1.3, 0.0);
  // A point `f` ahead of the rig and `x` to the right of its view axis, inside the room.
  auto inView = [&](double x, double f) {
    const Eigen::Vector3d fwd(-std::sin(yaw), 0, -std::cos(yaw)), right(std::cos(yaw), 0, -std::sin(yaw));
    Eigen::Vector3d p = rig + f * fwd + x * right;
    p.x() = std::clamp(p.x(), -W / 2 + 0.7, W / 2 - 0.7);
    p.z() = std::clamp(p.z(), -D + 0.7, 0.0);
    p.y() = 0.0;
    return p;
  };
  ceilingLights(b, m, -1.2, 1.2, 3.0, D - 1.0, H);
  const int wood = b.addMaterial("wood", {0.72, 0.58, 0.42}, m.plaster_tex, v.pick(0.50, 0.25, 0.70));
  const int metal = b.addMaterial("cabinet_metal", {0.78, 0.79, 0.80}, m.plaster_tex, v.pick(0.60, 0.30, 0.80));
  const int white = b.addMaterial("shelf_white", {0.95, 0.95, 0.94}, m.plaster_tex, v.pick(0.80, 0.60, 0.90));
  const int card = b.addMaterial("cardboard", {0.66, 0.50, 0.33}, m.plaster_tex, v.pick(0.45, 0.25, 0.60));
  const int black = b.addMaterial("black_plastic", {0.10, 0.10, 0.11}, -1, v.logPick(0.06, 0.03, 0.12));
  // Building structure: ceiling beams across the room and pilasters on the back wall give long
  // plane-plane creases (beam front/bottom, beam/ceiling, pilaster/wall).
  const int beams = rng.integer(1, 2);
  for (int i = 0; i < beams; ++i) {
    const double f = (beams == 1 ? rng.uniform(5.0, 6.5) : 4.3 + i * rng.uniform(2.6, 3.2)) * size;
    b.boxMinMax("ceiling_beam", at(-W / 2, H - rng.uniform(0.35, 0.45), f + 0.5), at(W / 2, H, f), m.walls);
  }
  const int pilasters = rng.integer(1, 2);
  for (int i = 0; i < pilasters; ++i) {
    const double px = (i == 0 ? -0.5 : 0.5) * W * rng.uniform(0.3, 0.6);
    b.boxMinMax("pilaster", at(px - 0.35, 0, D), at(px + 0.35, H, D - 0.35), m.walls);
  }
  // Two tall cabinets against the back wall, in the half the rig looks at, apart from each other.
  for (int i = 0; i < 2; ++i) {
    const double w = rng.uniform(0.8, 1.1), x = side * (0.3 + i * 0.45 * W / 2) * rng.uniform(0.9, 1.1);
    b.boxMinMax("cabinet", at(x - w / 2, 0, D - 0.01), at(x + w / 2, rng.uniform(1.5, 2.1), D - 0.65), metal);
  }
  // A bookcase along the side wall the rig looks at, and a whiteboard on the other wall.
  const double bf = rng.uniform(D - 4.0, D - 3.0);
  b.boxMinMax("bookcase", at(side * W / 2, 0, bf + 2.0), at(side * (W / 2 - 0.45), rng.uniform(1.8, 2.2), bf), white);
  const int wb = b.addTexture(whiteboardTexture(rng, n));
  const int wbm = b.addMaterial("whiteboard", {1, 1, 1}, wb, v.pick(0.80, 0.60, 0.90));
  b.decalAt("whiteboard", at(-side * W / 4, 1.5, D), kRight, kDown, 1.8, 0.9, wbm, b.luma(m.walls));
  // Free-standing blocks: filing cabinets, a counter and stacked boxes, turned 25-45 degrees.
  const int blocks = rng.integer(3, 4);
  for (int i = 0; i < blocks; ++i) {
    const double f = 3.6 + i * (D - 5.0) / blocks + rng.uniform(0.0, 0.8);
    const Eigen::Vector3d c = inView(rng.uniform(-0.45, 0.45) * f, f);
    const double w = rng.uniform(0.8, 1.4), h = rng.uniform(0.9, 1.2), d = rng.uniform(0.6, 0.8);
    b.box(i % 2 ? "counter" : "filing_cabinet", c + Eigen::Vector3d(0, h / 2, 0), {w / 2, h / 2, d / 2},
          i % 2 ? wood : metal, (rng.chance(0.5) ? 1 : -1) * rng.uniform(0.45, 0.8));
  }
  const int stacks = rng.integer(2, 3);
  for (int i = 0; i < stacks; ++i) {
    const double f = rng.uniform(3.5, D - 2.0), s0 = rng.uniform(0.6, 0.8);
    const Eigen::Vector3d c = inView(rng.uniform(-0.5, 0.5) * f, f);
    const double yb = rng.uniform(0.4, 0.8);
    b.box("box", c + Eigen::Vector3d(0, s0 / 2, 0), {s0 / 2, s0 / 2, s0 / 2}, card, yb);
    if (rng.chance(0.6)) {
      const double s1 = s0 * rng.uniform(0.6, 0.8);
      b.box("box", c + Eigen::Vector3d(0, s0 + s1 / 2, 0), {s1 / 2, s1 / 2, s1 / 2}, card, yb + rng.uniform(-0.3, 0.3));
    }
  }
  // One desk with a monitor.
  const double df = rng.uniform(4.0, 5.5);
  desk(b, rng, inView(rng.uniform(-0.3, 0.3) * df, df), rng.uniform(-0.4, 0.4), wood, metal, black);
  // A pillar turned 45 degrees: a floor-to-ceiling convex crease and two visible faces.
  const double pf = rng.uniform(5.5, D - 1.5);
  b.box("pillar", inView(rng.uniform(-0.35, 0.35) * pf, pf) + Eigen::Vector3d(0, H / 2, 0), {0.4, H / 2, 0.4}, m.walls,
        M_PI / 4 + rng.uniform(-0.15, 0.15));
  const int poster = b.addTexture(posterTexture(rng, n));
  const int pm = b.addMaterial("poster", {1, 1, 1}, poster, kFromTexture);  // paper: its print's luminance
  b.decalAt("poster", at(side * (W / 2 - 1.0), 1.6, D), kRight, kDown, 0.6, 0.85, pm, b.luma(m.walls));
  placeRig(&b.scene(), rig, 0.0, yaw * 180.0 / M_PI);
}

void buildCorridor(SceneBuilder& b, Rng& rng, double size, int n) {
  Vary& v = b.vary();
  const double W = v.pick(2.6, 2.2, 3.2), L = std::min(10.0, 8.0 * size + 1.0), H = v.pick(2.7, 2.5, 3.1);
  const IndoorMaterials m = indoorBase(b, rng, n, {0.90, 0.89, 0.84}, v.pick(0.65, 0.40, 0.85), {0.70, 0.68, 0.64},
                                       {0.64, 0.62, 0.58}, v.pick(0.40, 0.15, 0.55));
  b.room("corridor", at(-W / 2, 0, L), at(W / 2, H, -1.0), m.floor, m.walls, m.ceiling, 0.5);
  ceilingLights(b, m, 0.0, 0.0, 2.0, L - 1.0, H);
  const double wl = b.luma(m.walls);
  const std::vector<Rgb> leaves = {{0.55, 0.35, 0.20}, {0.20, 0.35, 0.55}, {0.75, 0.75, 0.72}, {0.60, 0.15, 0.12}};
  // Posters share a few textures (file size); doors share one door texture tinted per material.
  std::vector<int> posters;
  for (int i = 0; i < 3; ++i) posters.push_back(b.addTexture(posterTexture(rng, n)));
  const int door_tex = b.addTexture(doorTexture(rng, n, {0.80, 0.80, 0.80}));
  std::vector<int> door_mats, poster_mats;
  for (size_t i = 0; i < leaves.size(); ++i)
    door_mats.push_back(b.addMaterial("door", leaves[i], door_tex, v.pick(0.45, 0.25, 0.65)));
  for (int p : posters) poster_mats.push_back(b.addMaterial("poster", {1, 1, 1}, p, kFromTexture));
  for (double side : {-1.0, 1.0}) {
    // Along a side wall: right axis towards the far end (left wall) or the near end (right wall).
    const Eigen::Vector3d right = side < 0 ? kFar : kNear;
    double f = rng.uniform(2.6, 3.4);
    while (f < L - 1.0) {
      const Eigen::Vector3d wall = at(side * W / 2, 0, f);
      if (rng.chance(0.5)) {
        b.decalAt("door", wall + Eigen::Vector3d(0, 1.1, 0), right, kDown, 1.1, 2.2,
                  door_mats[static_cast<size_t>(rng.integer(0, 3))], wl);
        f += 1.1 + rng.uniform(0.6, 1.2);
      } else {
        b.decalAt("poster", wall + Eigen::Vector3d(0, rng.uniform(1.45, 1.65), 0), right, kDown, 0.6, 0.85,
                  poster_mats[static_cast<size_t>(rng.integer(0, 2))], wl);
        f += 0.6 + rng.uniform(0.5, 1.0);
      }
    }
  }
  // End wall: a door, a checkerboard target and a poster.
  const int checker = b.addTexture(checkerTexture(n, 7, 5, {0.05, 0.05, 0.05}, {0.97, 0.97, 0.97}));
  const int cm = b.addMaterial("checkerboard", {1, 1, 1}, checker, kFromTexture);
  const double target_scale = v.logPick(1.0, 0.8, 1.4);
  const double dx = rng.chance(0.5) ? -0.6 : 0.6;
  b.decalAt("door", at(dx, 1.1, L), kRight, kDown, 1.1, 2.2, door_mats[0], wl);
  b.decalAt("checkerboard", at(-dx * 0.9, 1.45, L), kRight, kDown, 0.9 * target_scale, 0.7 * target_scale, cm, wl);
  // Floor tape: a hazard strip and a plain line along the walls.
  const int tape_tex = b.addTexture(hazardTapeTexture(n));
  const int tape = b.addMaterial("hazard_tape", {1, 1, 1}, tape_tex, kFromTexture);
  const int line = b.addMaterial("floor_tape_white", {0.95, 0.95, 0.92}, -1, v.pick(0.75, 0.50, 0.90));
  const double fl = b.luma(m.floor);
  b.decal("floor_tape", at(-W / 2 + 0.25, 0, L - 0.5), Eigen::Vector3d(0.10, 0, 0), Eigen::Vector3d(0, 0, L - 2.5), tape,
          fl, false);
  b.decal("floor_line", at(W / 2 - 0.30, 0, L - 0.5), Eigen::Vector3d(0.05, 0, 0), Eigen::Vector3d(0, 0, L - 2.5), line,
          fl, false);
  placeRig(&b.scene(), at(-0.25, 1.3, 0.0), 0.0, rng.uniform(-4.0, 4.0));
}

void buildLab(SceneBuilder& b, Rng& rng, double size, int n) {
  Vary& v = b.vary();
  const double W = 8.5 * size, D = std::min(9.6, 8.4 * size), H = v.pick(3.2, 2.8, 3.6);
  // Dark walls and floor are what the kind is about: they stay at 3-15 %.
  const IndoorMaterials m = indoorBase(b, rng, n, {0.30, 0.30, 0.32}, v.logPick(0.08, 0.03, 0.15), {0.22, 0.22, 0.23},
                                       {0.18, 0.18, 0.18}, v.logPick(kFromTexture, 0.03, 0.12));
  b.room("lab", at(-W / 2, 0, D), at(W / 2, H, -1.0), m.floor, m.walls, m.ceiling, 0.6);
  const int white = b.addMaterial("white_paint", {0.95, 0.95, 0.95}, -1, v.pick(0.85, 0.60, 0.95));
  const int alu = b.addMaterial("aluminium", {0.80, 0.81, 0.83}, -1, v.pick(0.70, 0.45, 0.85));
  const int yellow = b.addMaterial("yellow_tube", {0.95, 0.80, 0.10}, -1, v.pick(0.75, 0.50, 0.85));
  // Chairs: four legs, a seat and a backrest on two posts.
  const int chairs = rng.integer(3, 5);
  for (int i = 0; i < chairs; ++i) {
    const double f = rng.uniform(3.2, 6.5), yaw = rng.uniform(-M_PI, M_PI);
    const Eigen::Vector3d c = at(rng.uniform(-0.8, 0.8) * (halfView(f) - 0.4), 0, f);
    const Eigen::Vector3d ex(std::cos(yaw), 0, -std::sin(yaw)), ez(std::sin(yaw), 0, std::cos(yaw));
    for (double sx : {-0.19, 0.19})
      for (double sz : {-0.19, 0.19})
        b.cylinder("chair_leg", c + sx * ex + sz * ez, c + sx * ex + sz * ez + Eigen::Vector3d(0, 0.45, 0), 0.012, white, 10);
    b.box("chair_seat", c + Eigen::Vector3d(0, 0.465, 0), {0.22, 0.015, 0.22}, white, yaw);
    for (double sx : {-0.19, 0.19})
      b.cylinder("chair_post", c + sx * ex - 0.19 * ez + Eigen::Vector3d(0, 0.48, 0),
                 c + sx * ex - 0.19 * ez + Eigen::Vector3d(0, 0.88, 0), 0.012, white, 10);
    b.box("chair_back", c - 0.20 * ez + Eigen::Vector3d(0, 0.80, 0), {0.21, 0.08, 0.01}, white, yaw);
  }
  // Tripods: three splayed legs, a centre column and a head.
  const int tripods = rng.integer(2, 4);
  for (int i = 0; i < tripods; ++i) {
    const double f = rng.uniform(3.5, 7.0), apex = rng.uniform(1.2, 1.5), spread = rng.uniform(0.35, 0.5);
    const Eigen::Vector3d c = at(rng.uniform(-0.8, 0.8) * (halfView(f) - 0.5), 0, f);
    const double t0 = rng.uniform(0, 2 * M_PI);
    for (int k = 0; k < 3; ++k) {
      const double t = t0 + k * 2.0 * M_PI / 3.0;
      b.cylinder("tripod_leg", c + Eigen::Vector3d(spread * std::cos(t), 0, spread * std::sin(t)),
                 c + Eigen::Vector3d(0, apex, 0), 0.013, alu, 10);
    }
    b.cylinder("tripod_column", c + Eigen::Vector3d(0, apex - 0.2, 0), c + Eigen::Vector3d(0, apex + 0.35, 0), 0.016, alu, 10);
    b.box("tripod_head", c + Eigen::Vector3d(0, apex + 0.41, 0), {0.06, 0.06, 0.06}, white);
  }
  // Pipes: horizontal runs across the whole width in front of the back wall, vertical risers.
  const int runs = rng.integer(2, 3);
  for (int i = 0; i < runs; ++i) {
    const double y = 2.1 + 0.3 * i + rng.uniform(0, 0.15), f = D - rng.uniform(0.7, 1.1);
    b.cylinder("pipe", at(-W / 2, y, f), at(W / 2, y, f), rng.uniform(0.035, 0.06), i % 2 ? yellow : white, 16);
  }
  const int risers = rng.integer(2, 4);
  for (int i = 0; i < risers; ++i) {
    const double f = D - rng.uniform(1.2, 2.0), x = rng.uniform(-0.85, 0.85) * halfView(f);
    b.cylinder("riser", at(x, 0, f), at(x, H, f), rng.uniform(0.04, 0.07), i % 2 ? alu : white, 16);
  }
  // An instrument rack: a cube frame of tubes.
  const double rf = rng.uniform(5.0, 6.5), rx = rng.uniform(-0.5, 0.5) * halfView(rf);
  const double rw = 0.35, rd = 0.3, rh = 1.4;
  for (double sx : {-rw, rw})
    for (double sz : {-rd, rd}) b.cylinder("rack_post", at(rx + sx, 0, rf + sz), at(rx + sx, rh, rf + sz), 0.015, alu, 10);
  for (double y : {0.5, 1.0, rh - 0.02})
    for (double sz : {-rd, rd}) b.cylinder("rack_bar", at(rx - rw, y, rf + sz), at(rx + rw, y, rf + sz), 0.012, alu, 10);
  // Lamp stands.
  const int lamps = rng.integer(1, 2);
  for (int i = 0; i < lamps; ++i) {
    const double f = rng.uniform(4.0, 7.5), x = rng.uniform(-0.8, 0.8) * halfView(f);
    b.cylinder("lamp_base", at(x, 0, f), at(x, 0.03, f), 0.18, white, 16);
    b.cylinder("lamp_pole", at(x, 0.03, f), at(x, 1.8, f), 0.014, white, 10);
  }
  placeRig(&b.scene(), at(0.0, 1.3, 0.0), 0.0);
}

}  // namespace mfcalib::sim::gen
