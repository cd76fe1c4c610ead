// lot: an open parking lot on dark asphalt. Its calibration edges are mostly ground paint (bay
// lines, back lines, aisle arrows and a crossing) and the silhouettes of tall lamp poles far away;
// parked cars, kerbs (15 cm steps: "narrow", not creases) and a far facade add few creases. The
// asphalt is dark (3-15 % with variation), so beyond some range only the paint returns strongly.
// Layout: rows of bays at 7-35 m, the whole lot turned by up to 20 degrees to the rig.
#include <algorithm>
#include <array>
#include <cmath>

#include "scene_generator/internal.hpp"

namespace mfcalib::sim::gen {
namespace {

const Eigen::Vector3d kRight(1, 0, 0), kDown(0, -1, 0);

/// The lot's own frame on the ground: u along the rows, w away from the rig, turned by `turn`.
struct LotFrame {
  double x0, f0, turn;
  double x(double u, double w) const { return x0 + u * std::cos(turn) + w * std::sin(turn); }
  double f(double u, double w) const { return f0 - u * std::sin(turn) + w * std::cos(turn); }
  /// Box yaw (about world y, SceneBuilder::box) whose x axis runs along u.
  double yaw() const { return -turn; }
};

/// A parked car: body, cabin and four wheels on ground point c. `heading` is a box yaw
/// (SceneBuilder::box): the car's width runs along the box's x axis, its length along z.
void car(SceneBuilder& b, Rng& rng, const Eigen::Vector3d& c, double heading, int paint, int glass, int tyre) {
  const double L = rng.uniform(4.0, 4.8), W = rng.uniform(1.7, 1.9);
  const Eigen::Vector3d across(std::cos(heading), 0, -std::sin(heading)), ahead(std::sin(heading), 0, std::cos(heading));
  b.box("car_body", c + Eigen::Vector3d(0, 0.65, 0), {W / 2, 0.35, L / 2}, paint, heading);
  const double cl = L * rng.uniform(0.45, 0.55);
  b.box("car_cabin", c + Eigen::Vector3d(0, 1.22, 0) + rng.uniform(-0.3, 0.3) * ahead, {W / 2 - 0.1, 0.22, cl / 2},
        glass, heading);
  for (double sa : {-1.0, 1.0})
    for (double sl : {-1.0, 1.0}) {
      const Eigen::Vector3d w = c + sl * (L / 2 - 0.75) * ahead + Eigen::Vector3d(0, 0.32, 0);
      b.cylinder("car_wheel", w + sa * (W / 2 - 0.12) * across, w + sa * (W / 2 + 0.02) * across, 0.32, tyre, 14);
    }
}

}  // namespace

void buildLot(SceneBuilder& b, Rng& rng, double size, int n) {
  Vary& v = b.vary();
  const int asphalt_tex = b.addTexture(asphaltTexture(rng, n));
  const int asphalt = b.addMaterial("asphalt", {0.85, 0.85, 0.85}, asphalt_tex, v.logPick(0.08, 0.03, 0.15));
  b.quad("lot", at(-70, 0, 95), Eigen::Vector3d(140, 0, 0), Eigen::Vector3d(0, 0, 98), asphalt, 2.0);
  const double gl = b.luma(asphalt);
  const int white = b.addMaterial("bay_paint", {0.92, 0.92, 0.88}, -1, v.pick(0.60, 0.35, 0.85));
  const int yellow = b.addMaterial("bay_paint_yellow", {0.93, 0.76, 0.12}, -1, v.pick(0.50, 0.30, 0.75));
  const int kerb_mat = b.addMaterial("kerb_concrete", {0.70, 0.70, 0.68}, -1, v.pick(0.35, 0.20, 0.55));
  const LotFrame lot{rng.uniform(-2.0, 2.0), 0.0, rng.uniform(-0.35, 0.35)};

  // Rows of bays: lines along w (slanted for angled parking), a back line, a kerb island behind.
  const int rows = rng.integer(2, 3);
  const double bay_w = v.pick(2.5, 2.3, 2.9), bay_d = 5.0;
  std::vector<std::array<double, 3>> bays;  // (u centre, w front, slant) of each bay, for the cars
  double w = rng.uniform(7.0, 9.0) * size;
  for (int r = 0; r < rows && w < 34.0; ++r) {
    const int count = rng.integer(6, 10);
    const double slant = rng.chance(0.35) ? rng.uniform(0.4, 0.8) : 0.0;  // tan of the bay angle
    const int mat = rng.chance(0.3) ? yellow : white;
    const double u0 = rng.uniform(-0.6, 0.2) * count * bay_w;
    for (int k = 0; k <= count; ++k) {
      const double u = u0 + k * bay_w;
      b.groundLine("bay_line", lot.x(u, w), lot.f(u, w), lot.x(u + slant * bay_d, w + bay_d), lot.f(u + slant * bay_d, w + bay_d),
                   0.12, mat, gl);
      if (k < count) bays.push_back({u + 0.5 * bay_w, w, slant});
    }
    const double ue = u0 + count * bay_w + slant * bay_d;
    b.groundLine("bay_back", lot.x(u0 + slant * bay_d, w + bay_d), lot.f(u0 + slant * bay_d, w + bay_d),
                 lot.x(ue, w + bay_d), lot.f(ue, w + bay_d), 0.12, mat, gl);
    if (rng.chance(0.6)) {  // kerb island behind the row
      const double uc = 0.5 * (u0 + ue), wc = w + bay_d + 0.6;
      b.box("kerb", at(lot.x(uc, wc), 0.075, lot.f(uc, wc)), {0.5 * (ue - u0), 0.075, 0.25}, kerb_mat, lot.yaw());
    }
    w += bay_d + rng.uniform(6.5, 9.0) * size;  // the aisle
  }
  // Aisle markings: a direction arrow and a pedestrian crossing.
  const int arrow_tex = b.addTexture(signTexture(n, 2));
  const int arrow = b.addMaterial("aisle_arrow", {1, 1, 1}, arrow_tex, v.pick(0.45, 0.30, 0.70));
  const double au = rng.uniform(-4.0, 4.0), aw = rng.uniform(4.5, 6.0) * size;
  b.decal("aisle_arrow", at(lot.x(au, aw), 0, lot.f(au, aw)), Eigen::Vector3d(1.6, 0, 0), Eigen::Vector3d(0, 0, 1.6),
          arrow, gl, true, 0.005);
  if (rng.chance(0.6)) {
    const double cu = rng.uniform(-6.0, 2.0), cw = rng.uniform(5.0, 6.5) * size;
    for (int i = 0; i < rng.integer(4, 6); ++i)
      b.groundLine("crossing", lot.x(cu + 0.9 * i, cw), lot.f(cu + 0.9 * i, cw), lot.x(cu + 0.9 * i, cw + 2.5),
                   lot.f(cu + 0.9 * i, cw + 2.5), 0.45, white, gl);
  }
  // Parked cars in some bays (bodies and cabins: the lot's few creases).
  const int metal = b.addMaterial("pole_metal", {0.55, 0.57, 0.60}, -1, v.pick(0.40, 0.20, 0.65));
  const int glass = b.addMaterial("car_glass", {0.12, 0.14, 0.16}, -1, 0.08);
  const int tyre = b.addMaterial("tyre", {0.06, 0.06, 0.06}, -1, 0.04);
  const std::vector<Rgb> paints = {{0.85, 0.85, 0.85}, {0.08, 0.08, 0.09}, {0.55, 0.56, 0.58}, {0.60, 0.08, 0.08},
                                   {0.10, 0.20, 0.45}, {0.75, 0.72, 0.60}};
  const int cars = std::min(static_cast<int>(bays.size()), rng.integer(1, 5));
  for (int i = 0; i < cars; ++i) {
    const auto& bay = bays[static_cast<size_t>(rng.integer(0, static_cast<int>(bays.size()) - 1))];
    const Rgb pc = paints[static_cast<size_t>(rng.integer(0, static_cast<int>(paints.size()) - 1))];
    const int paint = b.addMaterial("car_paint", pc, -1, std::clamp(0.7 * srgbLuma(pc) + 0.03, 0.04, 0.75));
    const double wc = bay[1] + 0.5 * bay_d, uc = bay[0] + bay[2] * 0.5 * bay_d;
    const double heading = lot.yaw() - std::atan(bay[2]);  // along the slanted bay lines
    car(b, rng, at(lot.x(uc, wc), 0, lot.f(uc, wc)), heading, paint, glass, tyre);
  }
  // Tall lamp poles, mostly far (14-38 m).
  const int poles = rng.integer(3, 6);
  for (int i = 0; i < poles; ++i) {
    const double f = rng.uniform(14.0, 38.0) * std::min(size, 1.0), x = rng.uniform(-0.5, 0.5) * f;
    const double h = rng.uniform(7.0, 10.0), r = rng.uniform(0.08, 0.13);
    b.cylinder("lamp_pole", at(x, 0, f), at(x, h, f), r, metal, 16);
    b.box("lamp_head", at(x, h + 0.08, f), {0.35, 0.08, 0.2}, metal);
  }
  // A long low building closing the lot, 34-42 m away.
  const double F = std::min(44.0, rng.uniform(34.0, 42.0) * size), H = rng.uniform(6.0, 11.0);
  const int plaster_tex = b.addTexture(plasterTexture(rng, n));
  const int facade = b.addMaterial("far_facade", {0.80, 0.78, 0.72}, plaster_tex, v.pick(0.45, 0.20, 0.75));
  b.boxMinMax("far_facade", at(-70, 0, F + 10.0), at(70, H, F), facade);
  if (rng.chance(0.6)) {
    const int win_tex = b.addTexture(windowTexture(rng, n));
    const int win = b.addMaterial("window", {1, 1, 1}, win_tex, kFromTexture);
    const double pitch = rng.uniform(3.0, 4.5);
    for (double x = -0.6 * F; x < 0.6 * F; x += pitch)
      b.decalAt("window", at(x, H * 0.55, F), kRight, kDown, 1.6, 1.8, win, b.luma(facade));
  }
  placeRig(&b.scene(), at(rng.uniform(-1.5, 1.5), 1.6, 0.0), -rng.uniform(5.0, 8.0), rng.uniform(-6.0, 6.0));
}

}  // namespace mfcalib::sim::gen
