// Procedural textures: everything is painted in code, no external assets. Colours are sRGB. Each
// texture returns the boundaries it painted (UV) so decals and tiles can report texture edges.
#include <algorithm>
#include <cmath>

#include "scene_generator/internal.hpp"

namespace mfcalib::sim::gen {
namespace {

const std::vector<Rgb>& boldPalette() {
  static const std::vector<Rgb> p = {{0.80, 0.10, 0.12}, {0.05, 0.30, 0.65}, {0.95, 0.70, 0.05}, {0.10, 0.55, 0.25},
                                     {0.10, 0.10, 0.12}, {0.55, 0.15, 0.55}, {0.95, 0.45, 0.10}, {0.15, 0.60, 0.70}};
  return p;
}
Rgb pick(Rng& rng, const std::vector<Rgb>& p) { return p[static_cast<size_t>(rng.integer(0, static_cast<int>(p.size()) - 1))]; }

TextureArt done(Canvas& c, const std::string& name, bool repeat) {
  TextureArt art;
  art.texture = c.finish(name, repeat, &art.edges);
  return art;
}

}  // namespace

TextureArt posterTexture(Rng& rng, int n) {
  const std::vector<Rgb> paper = {{0.96, 0.95, 0.92}, {0.98, 0.93, 0.80}, {0.88, 0.93, 0.97}, {0.97, 0.97, 0.97}};
  const Rgb bg = pick(rng, paper);
  Canvas c(n, static_cast<int>(std::lround(n * 1.414)), bg);
  const Rgb accent = pick(rng, boldPalette());
  c.rect(0.0, 0.0, 1.0, rng.uniform(0.10, 0.18), accent);  // title bar
  // Headline: a row of large dark word blocks under the bar (big enough to be edges at 5-10 m).
  double u = 0.08;
  const double hv = rng.uniform(0.20, 0.24);
  while (u < 0.85) {
    const double w = rng.uniform(0.10, 0.25);
    c.rect(u, hv, std::min(0.92, u + w), hv + 0.045, {0.08, 0.08, 0.10});
    u += w + 0.04;
  }
  // Two to four bold shapes.
  const int shapes = rng.integer(2, 4);
  for (int i = 0; i < shapes; ++i) {
    const Rgb col = pick(rng, boldPalette());
    const double cu = rng.uniform(0.25, 0.75), cv = rng.uniform(0.38, 0.62), r = rng.uniform(0.10, 0.20);
    switch (rng.integer(0, 2)) {
      case 0: c.rect(cu - r, cv - r * 0.7, cu + r, cv + r * 0.7, col); break;
      case 1: c.circle(cu, cv, r, col); break;
      default: c.polygon({{cu, cv - r}, {cu + r, cv + r * 0.8}, {cu - r, cv + r * 0.8}}, col); break;
    }
  }
  // Body text: lines of small word blocks, too fine to be calibration edges (not recorded).
  for (double v = 0.74; v < 0.93; v += 0.028) {
    u = 0.08;
    while (u < 0.88) {
      const double w = rng.uniform(0.03, 0.12);
      c.rect(u, v, std::min(0.92, u + w), v + 0.012, {0.25, 0.25, 0.28}, false);
      u += w + 0.02;
    }
  }
  return done(c, "poster", false);
}

TextureArt checkerTexture(int n, int cols, int rows, const Rgb& a, const Rgb& b) {
  // One white square of margin all round, as on a printed target.
  const double su = 1.0 / (cols + 2), sv = 1.0 / (rows + 2);
  Canvas c(n, static_cast<int>(std::lround(n * static_cast<double>(rows + 2) / (cols + 2))), {0.97, 0.97, 0.97});
  for (int j = 0; j < rows; ++j)
    for (int i = 0; i < cols; ++i) c.rect((i + 1) * su, (j + 1) * sv, (i + 2) * su, (j + 2) * sv, (i + j) % 2 ? b : a);
  return done(c, "checkerboard", false);
}

TextureArt brickTexture(Rng& rng, int n) {
  // Square tile: 7 courses of 2 bricks (0.52 m tile: 0.25 m bricks, 1 cm mortar, 7.4 cm courses).
  const Rgb mortar(0.72, 0.70, 0.66);
  Canvas c(n, n, mortar);
  const int courses = 7;
  const double ch = 1.0 / courses, gap = 0.01 / 0.52;
  for (int k = 0; k < courses; ++k) {
    const double off = (k % 2) ? 0.25 : 0.0;
    for (int i = -1; i < 2; ++i) {
      const Rgb col = Rgb(0.55, 0.22, 0.14) * rng.uniform(0.80, 1.15);
      const double u0 = off + i * 0.5 + gap / 2, u1 = off + (i + 1) * 0.5 - gap / 2;
      c.rect(std::max(0.0, u0), k * ch + gap / 2, std::min(1.0, u1), (k + 1) * ch - gap / 2, col);
    }
  }
  c.noise(rng, 0.08, 16);
  return done(c, "brick", true);
}

TextureArt floorTileTexture(Rng& rng, int n, const Rgb& tile, const Rgb& grout) {
  Canvas c(n, n, grout);
  c.rect(0.012, 0.012, 0.988, 0.988, tile);
  c.noise(rng, 0.05, 8);
  return done(c, "floor_tile", true);
}

TextureArt plasterTexture(Rng& rng, int n) {
  Canvas c(n, n, {0.92, 0.92, 0.92});
  c.noise(rng, 0.05, 6);
  c.noise(rng, 0.02, 24);
  return done(c, "plaster", true);
}

TextureArt asphaltTexture(Rng& rng, int n) {
  Canvas c(n, n, {0.30, 0.30, 0.31});
  c.noise(rng, 0.20, 6);
  c.noise(rng, 0.12, 32);
  return done(c, "asphalt", true);
}

TextureArt grassTexture(Rng& rng, int n) {
  Canvas c(n, n, {0.30, 0.45, 0.18});
  c.noise(rng, 0.25, 5);
  c.noise(rng, 0.15, 40);
  return done(c, "grass", true);
}

TextureArt foliageTexture(Rng& rng, int n) {
  Canvas c(n, n, {0.12, 0.30, 0.10});
  for (int i = 0; i < 60; ++i)  // leaf clusters: soft blobs, no boundaries worth calling edges
    c.circle(rng.uniform(0.05, 0.95), rng.uniform(0.05, 0.95), rng.uniform(0.02, 0.07),
             Rgb(0.20, 0.42, 0.15) * rng.uniform(0.7, 1.3), false);
  c.noise(rng, 0.35, 12);
  return done(c, "foliage", true);
}

TextureArt hazardTapeTexture(int n) {
  Canvas c(n, n / 4, {0.95, 0.78, 0.05});
  // Stripes at 45 degrees in world units: the tile is 4:1, so a stripe spans 0.25 in u over 1 in v.
  for (int i = -1; i < 4; ++i) {
    const double u = i * 0.25;
    c.polygon({{u, 0.0}, {u + 0.125, 0.0}, {u + 0.125 + 0.25, 1.0}, {u + 0.25, 1.0}}, {0.08, 0.08, 0.08});
  }
  return done(c, "hazard_tape", true);
}

TextureArt doorTexture(Rng& rng, int n, const Rgb& leaf) {
  // Decal of 1.1 m x 2.2 m: frame 5 cm, leaf, vision panel, handle, kick plate.
  Canvas c(n / 2, n, {0.80, 0.80, 0.78});
  const double fu = 0.05 / 1.1, fv = 0.05 / 2.2;
  c.rect(fu, fv, 1.0 - fu, 1.0, leaf);
  if (rng.chance(0.6)) c.rect(0.35, 0.15, 0.65, 0.40, {0.18, 0.22, 0.26});
  c.rect(0.78, 0.47, 0.88, 0.50, {0.75, 0.75, 0.78});
  c.rect(fu, 0.90, 1.0 - fu, 0.98, {0.65, 0.65, 0.66});
  return done(c, "door", false);
}

TextureArt windowTexture(Rng& rng, int n) {
  Canvas c(n, n, {0.93, 0.93, 0.90});  // frame
  const Rgb glass = Rgb(0.16, 0.22, 0.28) * rng.uniform(0.8, 1.2);
  c.rect(0.07, 0.07, 0.47, 0.93, glass);
  c.rect(0.53, 0.07, 0.93, 0.93, glass);
  if (rng.chance(0.5)) c.rect(0.53, 0.07, 0.93, 0.30, {0.80, 0.78, 0.70});  // a blind half down
  return done(c, "window", false);
}

TextureArt signTexture(int n, int design) {
  Canvas c(n, n, {0.97, 0.97, 0.97});
  const Rgb red(0.80, 0.08, 0.10), black(0.05, 0.05, 0.05), blue(0.05, 0.25, 0.65), white(0.97, 0.97, 0.97);
  switch (design % 4) {
    case 0:  // speed limit: red ring, two digit blocks
      c.circle(0.5, 0.5, 0.49, red);
      c.circle(0.5, 0.5, 0.37, white);
      c.rect(0.30, 0.33, 0.46, 0.67, black);
      c.rect(0.54, 0.33, 0.70, 0.67, black);
      break;
    case 1:  // warning triangle
      c.polygon({{0.5, 0.06}, {0.96, 0.90}, {0.04, 0.90}}, red);
      c.polygon({{0.5, 0.24}, {0.83, 0.82}, {0.17, 0.82}}, white);
      c.rect(0.46, 0.42, 0.54, 0.68, black);
      break;
    case 2:  // information: blue field, white arrow
      c.rect(0.0, 0.0, 1.0, 1.0, blue);
      c.polygon({{0.25, 0.42}, {0.55, 0.42}, {0.55, 0.28}, {0.80, 0.50}, {0.55, 0.72}, {0.55, 0.58}, {0.25, 0.58}},
                white);
      break;
    default: {  // stop-like octagon with a white bar
      std::vector<Eigen::Vector2d> oct;
      for (int i = 0; i < 8; ++i) {
        const double t = M_PI / 8 + i * M_PI / 4;
        oct.emplace_back(0.5 + 0.48 * std::cos(t), 0.5 + 0.48 * std::sin(t));
      }
      c.polygon(oct, red);
      c.rect(0.22, 0.43, 0.78, 0.57, white);
    }
  }
  return done(c, "sign" + std::to_string(design % 4), false);
}

TextureArt whiteboardTexture(Rng& rng, int n) {
  Canvas c(n, n / 2, {0.62, 0.63, 0.66});  // aluminium frame
  c.rect(0.02, 0.04, 0.98, 0.96, {0.97, 0.97, 0.97});
  for (int i = 0; i < 5; ++i) {  // marker strokes
    const double u = rng.uniform(0.08, 0.6), v = rng.uniform(0.12, 0.85);
    c.rect(u, v, u + rng.uniform(0.1, 0.3), v + 0.02, pick(rng, boldPalette()), false);
  }
  return done(c, "whiteboard", false);
}

TextureArt toneTexture(Rng& rng, int n, double grey, double delta) {
  // Grey shapes a step `delta` (sRGB luma) lighter or darker than the ground: a faded notice board.
  auto tone = [&](double sign) { const double g = std::clamp(grey + sign * delta, 0.0, 1.0); return Rgb(g, g, g); };
  Canvas c(n, n, {grey, grey, grey});
  c.rect(0.0, 0.0, 1.0, rng.uniform(0.12, 0.2), tone(rng.chance(0.5) ? 1.0 : -1.0));
  // One tone for all shapes, so where two overlap there is no step of twice delta.
  const Rgb col = tone(rng.chance(0.5) ? 1.0 : -1.0);
  const int shapes = rng.integer(2, 4);
  for (int i = 0; i < shapes; ++i) {
    const double cu = rng.uniform(0.25, 0.75), cv = rng.uniform(0.4, 0.75), r = rng.uniform(0.1, 0.2);
    if (rng.chance(0.5)) c.rect(cu - r, cv - 0.7 * r, cu + r, cv + 0.7 * r, col);
    else c.circle(cu, cv, r, col);
  }
  c.noise(rng, 0.02, 12);
  return done(c, "tone", false);
}

}  // namespace mfcalib::sim::gen
