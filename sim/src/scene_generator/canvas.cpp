// The generator's random stream and raster canvas. Shapes are anti-aliased by 4x4 supersampling
// so the camera sees soft, realistic paint boundaries; every outline is remembered in UV so the edge
// analysis knows where the texture edges are, and its contrast is measured on the finished image.
#include <algorithm>
#include <cmath>

#include "mfcalib/core/error.hpp"
#include "scene_generator/internal.hpp"

namespace mfcalib::sim::gen {

Rng::Rng(std::uint64_t seed, std::uint64_t stream)
    : state_(seed * 0x9E3779B97F4A7C15ull ^ (stream + 0x632BE59BD9B4E019ull) * 0xBF58476D1CE4E5B9ull) {
  next();
}

std::uint64_t Rng::next() {  // splitmix64 (Steele, Lea, Flood 2014)
  std::uint64_t z = (state_ += 0x9E3779B97F4A7C15ull);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

double Rng::uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }
double Rng::uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
int Rng::integer(int lo, int hi) {
  const auto span = static_cast<std::uint64_t>(hi - lo + 1);
  return lo + static_cast<int>(next() % span);
}

double Vary::logPick(double base, double lo, double hi) {
  if (!on_) return base;
  return lo * std::exp(rng_.uniform() * std::log(hi / lo));
}

Rgb Vary::tint(const Rgb& base, double amount) {
  if (!on_) return base;
  Rgb c = base;
  for (int k = 0; k < 3; ++k) c[k] = std::clamp(c[k] * rng_.uniform(1.0 - amount, 1.0 + amount), 0.0, 1.0);
  return c;
}

std::uint64_t hashString(const std::string& s) {
  std::uint64_t h = 1469598103934665603ull;
  for (unsigned char c : s) h = (h ^ c) * 1099511628211ull;
  return h;
}

double srgbToLinear(double v) { return v <= 0.04045 ? v / 12.92 : std::pow((v + 0.055) / 1.055, 2.4); }
double linearToSrgb(double v) {
  v = std::clamp(v, 0.0, 1.0);
  return v <= 0.0031308 ? 12.92 * v : 1.055 * std::pow(v, 1.0 / 2.4) - 0.055;
}
double srgbLuma(const Rgb& c) {
  return linearToSrgb(0.2126 * srgbToLinear(c.x()) + 0.7152 * srgbToLinear(c.y()) + 0.0722 * srgbToLinear(c.z()));
}

Canvas::Canvas(int width, int height, const Rgb& background)
    : w_(width), h_(height), px_(static_cast<size_t>(width) * static_cast<size_t>(height), background) {
  if (width < 4 || height < 4) throw Error("scene generator: texture too small");
}

Rgb Canvas::pixel(int x, int y) const {
  x = ((x % w_) + w_) % w_;
  y = ((y % h_) + h_) % h_;
  return px_[static_cast<size_t>(y) * static_cast<size_t>(w_) + static_cast<size_t>(x)];
}

void Canvas::cover(double u0, double v0, double u1, double v1, const Rgb& c,
                   const std::function<bool(double, double)>& inside) {
  const int x0 = std::max(0, static_cast<int>(std::floor(u0 * w_)));
  const int x1 = std::min(w_ - 1, static_cast<int>(std::ceil(u1 * w_)));
  const int y0 = std::max(0, static_cast<int>(std::floor(v0 * h_)));
  const int y1 = std::min(h_ - 1, static_cast<int>(std::ceil(v1 * h_)));
  constexpr int kSub = 4;
  for (int y = y0; y <= y1; ++y) {
    for (int x = x0; x <= x1; ++x) {
      int hits = 0;
      for (int sy = 0; sy < kSub; ++sy)
        for (int sx = 0; sx < kSub; ++sx)
          hits += inside((x + (sx + 0.5) / kSub) / w_, (y + (sy + 0.5) / kSub) / h_) ? 1 : 0;
      if (hits == 0) continue;
      const double a = static_cast<double>(hits) / (kSub * kSub);
      Rgb& p = px_[static_cast<size_t>(y) * static_cast<size_t>(w_) + static_cast<size_t>(x)];
      p = (1.0 - a) * p + a * c;
    }
  }
}

void Canvas::rect(double u0, double v0, double u1, double v1, const Rgb& c, bool edges) {
  if (u1 < u0) std::swap(u0, u1);
  if (v1 < v0) std::swap(v0, v1);
  cover(u0, v0, u1, v1, c, [&](double u, double v) { return u >= u0 && u < u1 && v >= v0 && v < v1; });
  if (!edges) return;
  segs_.push_back({{u0, v0}, {u1, v0}});
  segs_.push_back({{u1, v0}, {u1, v1}});
  segs_.push_back({{u1, v1}, {u0, v1}});
  segs_.push_back({{u0, v1}, {u0, v0}});
}

void Canvas::circle(double uc, double vc, double r, const Rgb& c, bool edges) {
  const double rv = r * w_ / h_;  // r is in units of the width: a round circle on a non-square canvas
  cover(uc - r, vc - rv, uc + r, vc + rv, c, [&](double u, double v) {
    const double du = (u - uc) / r, dv = (v - vc) / rv;
    return du * du + dv * dv < 1.0;
  });
  if (!edges) return;
  constexpr int kSides = 24;
  for (int i = 0; i < kSides; ++i) {
    const double t0 = 2.0 * M_PI * i / kSides, t1 = 2.0 * M_PI * (i + 1) / kSides;
    segs_.push_back({{uc + r * std::cos(t0), vc + rv * std::sin(t0)}, {uc + r * std::cos(t1), vc + rv * std::sin(t1)}});
  }
}

void Canvas::polygon(const std::vector<Eigen::Vector2d>& uv, const Rgb& c, bool edges) {
  Eigen::Vector2d lo = uv.front(), hi = uv.front();
  for (const auto& p : uv) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  cover(lo.x(), lo.y(), hi.x(), hi.y(), c, [&](double u, double v) {  // even-odd rule
    bool in = false;
    for (size_t i = 0, j = uv.size() - 1; i < uv.size(); j = i++) {
      if ((uv[i].y() > v) != (uv[j].y() > v) &&
          u < (uv[j].x() - uv[i].x()) * (v - uv[i].y()) / (uv[j].y() - uv[i].y()) + uv[i].x())
        in = !in;
    }
    return in;
  });
  if (!edges) return;
  for (size_t i = 0; i < uv.size(); ++i) segs_.push_back({uv[i], uv[(i + 1) % uv.size()]});
}

void Canvas::noise(Rng& rng, double amplitude, int cells, bool tileable) {
  const int g = std::max(2, cells);
  std::vector<double> lattice(static_cast<size_t>((g + 1) * (g + 1)));
  for (auto& v : lattice) v = rng.uniform(-1.0, 1.0);
  if (tileable)  // wrap the last row/column onto the first so the tile repeats without a seam
    for (int i = 0; i <= g; ++i) {
      lattice[static_cast<size_t>(i * (g + 1) + g)] = lattice[static_cast<size_t>(i * (g + 1))];
      lattice[static_cast<size_t>(g * (g + 1) + i)] = lattice[static_cast<size_t>(i)];
    }
  auto smooth = [](double t) { return t * t * (3.0 - 2.0 * t); };
  for (int y = 0; y < h_; ++y) {
    for (int x = 0; x < w_; ++x) {
      const double gx = (x + 0.5) / w_ * g, gy = (y + 0.5) / h_ * g;
      const int ix = std::min(g - 1, static_cast<int>(gx)), iy = std::min(g - 1, static_cast<int>(gy));
      const double tx = smooth(gx - ix), ty = smooth(gy - iy);
      auto L = [&](int i, int j) { return lattice[static_cast<size_t>(j * (g + 1) + i)]; };
      const double n = (1 - ty) * ((1 - tx) * L(ix, iy) + tx * L(ix + 1, iy)) +
                       ty * ((1 - tx) * L(ix, iy + 1) + tx * L(ix + 1, iy + 1));
      Rgb& p = px_[static_cast<size_t>(y) * static_cast<size_t>(w_) + static_cast<size_t>(x)];
      p = (p * (1.0 + amplitude * n)).cwiseMax(0.0).cwiseMin(1.0);
    }
  }
}

GenTexture Canvas::finish(const std::string& name, bool repeat, std::vector<UvSegment>* edges,
                          double min_contrast) const {
  GenTexture t;
  t.name = name;
  t.repeat = repeat;
  t.image.width = w_;
  t.image.height = h_;
  t.image.channels = 3;
  t.image.data.resize(px_.size() * 3);
  double lum = 0.0;
  for (size_t i = 0; i < px_.size(); ++i) {
    for (int c = 0; c < 3; ++c)
      t.image.data[i * 3 + static_cast<size_t>(c)] =
          static_cast<std::uint8_t>(std::lround(std::clamp(px_[i][c], 0.0, 1.0) * 255.0));
    const Rgb q(t.image.data[i * 3] / 255.0, t.image.data[i * 3 + 1] / 255.0, t.image.data[i * 3 + 2] / 255.0);
    lum += 0.2126 * srgbToLinear(q.x()) + 0.7152 * srgbToLinear(q.y()) + 0.0722 * srgbToLinear(q.z());
  }
  t.mean_luminance = lum / static_cast<double>(px_.size());
  if (edges == nullptr) return t;
  // Contrast across each boundary: median over 9 stations of the luma step 2 texels either side.
  auto luma = [&](double u, double v) {
    int x = static_cast<int>(std::floor(u * w_)), y = static_cast<int>(std::floor(v * h_));
    if (!repeat) {
      x = std::clamp(x, 0, w_ - 1);
      y = std::clamp(y, 0, h_ - 1);
    }
    return srgbLuma(pixel(x, y));
  };
  for (const UvSegment& s : segs_) {
    Eigen::Vector2d d((s.b - s.a).x() * w_, (s.b - s.a).y() * h_);
    if (d.norm() < 1e-9) continue;
    const Eigen::Vector2d n = Eigen::Vector2d(-d.y(), d.x()).normalized();
    std::vector<double> steps;
    for (int k = 0; k < 9; ++k) {
      const Eigen::Vector2d p = s.a + (k + 0.5) / 9.0 * (s.b - s.a);
      const Eigen::Vector2d o(2.0 * n.x() / w_, 2.0 * n.y() / h_);
      steps.push_back(std::abs(luma(p.x() + o.x(), p.y() + o.y()) - luma(p.x() - o.x(), p.y() - o.y())));
    }
    std::nth_element(steps.begin(), steps.begin() + 4, steps.end());
    if (steps[4] < min_contrast) continue;
    UvSegment e = s;
    e.contrast = steps[4];
    edges->push_back(e);
  }
  return t;
}

}  // namespace mfcalib::sim::gen
