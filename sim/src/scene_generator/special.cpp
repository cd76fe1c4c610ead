// Special-purpose kinds.
//  degenerate: one wall filling the whole field of view with vertical stripes only. Every edge is
//    parallel and lies on one plane, so the image residuals cannot see a shift along the stripes or a
//    tilt about the horizontal axis: a calibrator must report failure, not an answer.
//  beam: the beam-bias study (paper Sec. III-C). Bright thin boards stand on dark ground in front of
//    a dark far wall, each wider than the field of view, staggered so every upper edge is seen above
//    the nearer board. The only depth-discontinuous edges are these horizontal upper edges, crossed by
//    the Avia's wide (0.28 degree, vertical) beam axis; vertical constraints come from painted
//    stripes and the far wall's vertical concave corner, which are depth-continuous.
#include <cmath>

#include "scene_generator/internal.hpp"

namespace mfcalib::sim::gen {
namespace {
const Eigen::Vector3d kRight(1, 0, 0), kDown(0, -1, 0);
}

void buildDegenerate(SceneBuilder& b, Rng& rng, double size, int n) {
  const double F = 8.0 * size;
  const int plaster = b.addTexture(plasterTexture(rng, n));
  Vary& v = b.vary();
  const int wall = b.addMaterial("wall", {0.80, 0.80, 0.78}, plaster, v.pick(0.60, 0.30, 0.80));
  const int paint = b.addMaterial("stripe_paint", {0.10, 0.12, 0.18}, -1, v.logPick(0.08, 0.03, 0.15));
  // The wall extends far beyond the Avia's 77 degree vertical and 70 degree horizontal field.
  b.quad("wall", at(-30, 20, F), Eigen::Vector3d(60, 0, 0), Eigen::Vector3d(0, -34, 0), wall, 1.0);
  const int stripes = rng.integer(3, 6);
  for (int i = 0; i < stripes; ++i) {
    const double x = rng.uniform(-0.5, 0.5) * F, w = rng.uniform(0.2, 0.7);
    b.decal("stripe", at(x - w / 2, 20, F), Eigen::Vector3d(w, 0, 0), Eigen::Vector3d(0, -34, 0), paint, b.luma(wall), false);
  }
  placeRig(&b.scene(), at(0.0, 1.5, 0.0), 0.0);
}

void buildBeam(SceneBuilder& b, Rng& rng, double size, int n) {
  const int asphalt_tex = b.addTexture(asphaltTexture(rng, n));
  Vary& v = b.vary();
  const int ground = b.addMaterial("dark_ground", {0.55, 0.55, 0.55}, asphalt_tex, v.logPick(0.06, 0.03, 0.10));
  b.quad("ground", at(-60, 0, 60), Eigen::Vector3d(120, 0, 0), Eigen::Vector3d(0, 0, 63), ground, 2.0);
  // Far wall: two dark planes meeting in a vertical concave corner, about 22 m away.
  const int plaster = b.addTexture(plasterTexture(rng, n));
  const int dark = b.addMaterial("dark_wall", {0.20, 0.20, 0.21}, plaster, v.logPick(0.05, 0.03, 0.10));
  const double xv = rng.uniform(-2.0, 2.0), fa = 23.0 * size, fw = fa - 12.0, wx = 30.0, wh = 25.0;
  b.quad("far_wall_left", at(-wx, wh, fw), Eigen::Vector3d(xv + wx, 0, -(fa - fw)), Eigen::Vector3d(0, -wh, 0), dark);
  b.quad("far_wall_right", at(xv, wh, fa), Eigen::Vector3d(wx - xv, 0, fa - fw), Eigen::Vector3d(0, -wh, 0), dark);
  FeatureEdge corner;  // the wall corner: a geometric edge the quads do not add by themselves
  corner.kind = FeatureEdge::Kind::kGeometric;
  corner.a = at(xv, 0, fa);
  corner.b = at(xv, wh, fa);
  corner.feature_width = 10.0;
  corner.mesh = static_cast<int>(b.scene().meshes.size()) - 1;
  b.scene().edges.push_back(corner);
  // Bright boards: 2 cm thick, wider than the field of view, staggered in range and height.
  const int white = b.addMaterial("bright_board", {0.92, 0.92, 0.90}, -1, v.pick(0.90, 0.70, 0.95));
  const int stripe = b.addMaterial("board_stripe", {0.15, 0.15, 0.16}, -1, v.pick(0.10, 0.05, 0.20));
  const double ranges[3] = {5.0, 9.5, 14.5}, heights[3] = {0.8, 1.35, 2.1};
  for (int i = 0; i < 3; ++i) {
    const double f = (ranges[i] + rng.uniform(-0.4, 0.4)) * size, h = heights[i] + rng.uniform(-0.05, 0.05);
    const double half = 0.9 * f + 3.0;
    b.boxMinMax("board", at(-half, 0, f + 0.02), at(half, h, f), white);
    for (double x = -0.5 * f + rng.uniform(0, 1.5); x < 0.5 * f; x += rng.uniform(1.8, 3.0))
      b.decal("board_stripe", at(x, h - 0.02, f), Eigen::Vector3d(0.12, 0, 0), Eigen::Vector3d(0, -(h - 0.04), 0), stripe,
              b.luma(white), false, 0.003);
  }
  placeRig(&b.scene(), at(0.0, 1.5, 0.0), 0.0);
}

}  // namespace mfcalib::sim::gen
