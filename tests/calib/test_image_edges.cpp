// Image edges: Canny on drawn shapes, sub-pixel positions of steps and shaded limbs, the component
// filter, the exact k-NN of the pixel index, and the
// distance transform.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>

#include "mfcalib/calib/image_edges/image_edges.hpp"
#include "mfcalib/core/error.hpp"

using namespace mfcalib;
using namespace mfcalib::calib;

namespace {
Image8 blank(int w, int h, std::uint8_t v) {
  Image8 im;
  im.width = w;
  im.height = h;
  im.channels = 1;
  im.data.assign(static_cast<std::size_t>(w) * h, v);
  return im;
}
}  // namespace

TEST(ImageEdges, RectangleEdgesLieOnItsBoundary) {
  Image8 im = blank(200, 150, 40);
  for (int y = 50; y < 100; ++y)
    for (int x = 60; x < 140; ++x) im.data[static_cast<std::size_t>(y) * 200 + x] = 200;
  for (int y = 10; y < 13; ++y)  // a 3x3 speck: Canny rings it with a tiny component that must be dropped
    for (int x = 10; x < 13; ++x) im.data[static_cast<std::size_t>(y) * 200 + x] = 255;
  const ImageEdgeResult r = extractImageEdges(im, ImageEdgeOptions{});
  ASSERT_GT(r.edges.pixels.size(), 240u);  // a one-pixel outline: perimeter about 2 * (80 + 50)
  EXPECT_GE(r.dropped_components, 1u);
  for (const auto& p : r.edges.pixels) {
    // Every edge pixel within 1.5 px of the rectangle outline (x = 59.5 / 139.5, y = 49.5 / 99.5).
    const double dx = std::min(std::abs(p.x() - 59.5), std::abs(p.x() - 139.5));
    const double dy = std::min(std::abs(p.y() - 49.5), std::abs(p.y() - 99.5));
    const bool on_vertical = dx <= 1.5 && p.y() >= 48 && p.y() <= 101;
    const bool on_horizontal = dy <= 1.5 && p.x() >= 58 && p.x() <= 141;
    EXPECT_TRUE(on_vertical || on_horizontal) << p.transpose();
  }
  EXPECT_NEAR(r.edges.distanceAt(100, 20, 99.f), 29.5f, 1.6f);
  EXPECT_EQ(r.edges.distanceAt(-5, 20, 99.f), 99.f);
}

TEST(ImageEdges, UniformImageHasNoEdges) {
  const ImageEdgeResult r = extractImageEdges(blank(64, 48, 128), ImageEdgeOptions{});
  EXPECT_TRUE(r.edges.pixels.empty());
  EXPECT_EQ(r.edges.index.size(), 0u);
  int idx[4];
  double d2[4];
  EXPECT_EQ(r.edges.index.knn({10, 10}, 4, 50, idx, d2), 0);
}

TEST(ImageEdges, ColourInputAndBadOptions) {
  Image8 im;
  im.width = 32;
  im.height = 32;
  im.channels = 3;
  im.data.assign(32 * 32 * 3, 0);
  for (int y = 0; y < 32; ++y)
    for (int x = 16; x < 32; ++x)
      for (int c = 0; c < 3; ++c) im.data[(static_cast<std::size_t>(y) * 32 + x) * 3 + c] = 255;
  ImageEdgeOptions o;
  o.min_component_px = 5;
  EXPECT_GT(extractImageEdges(im, o).edges.pixels.size(), 20u);
  o.canny_low = 200;
  o.canny_high = 100;
  EXPECT_THROW(extractImageEdges(im, o), Error);
  EXPECT_THROW(extractImageEdges(Image8{}, ImageEdgeOptions{}), Error);
}

TEST(PixelIndex, KnnIsExact) {
  std::mt19937_64 rng(1);
  std::uniform_int_distribution<int> ux(0, 299), uy(0, 199);
  std::vector<Eigen::Vector2d> pts;
  for (int i = 0; i < 3000; ++i) pts.emplace_back(ux(rng), uy(rng));
  PixelIndex index;
  index.build(pts, 300, 200);
  std::uniform_real_distribution<double> qx(-20, 320), qy(-20, 220);
  for (int t = 0; t < 200; ++t) {
    const Eigen::Vector2d q(qx(rng), qy(rng));
    const double radius = 25.0;
    int idx[7];
    double d2[7];
    const int n = index.knn(q, 7, radius, idx, d2);
    std::vector<double> all;
    for (const auto& p : pts)
      if ((p - q).norm() <= radius) all.push_back((p - q).squaredNorm());
    std::sort(all.begin(), all.end());
    ASSERT_EQ(n, static_cast<int>(std::min<std::size_t>(7, all.size())));
    for (int k = 0; k < n; ++k) {
      EXPECT_DOUBLE_EQ(d2[k], all[static_cast<std::size_t>(k)]);
      EXPECT_DOUBLE_EQ((index.point(idx[k]) - q).squaredNorm(), d2[k]);
    }
  }
}

TEST(ImageEdges, FromMaskAndDistanceTransform) {
  std::vector<std::uint8_t> mask(100 * 80, 0);
  for (int y = 0; y < 80; ++y) mask[static_cast<std::size_t>(y) * 100 + 30] = 1;  // a vertical line at x = 30
  const ImageEdges e = imageEdgesFromMask(100, 80, mask);
  EXPECT_EQ(e.pixels.size(), 80u);
  EXPECT_NEAR(e.distanceAt(50, 40, 0.f), 20.f, 0.01f);
  EXPECT_NEAR(e.distanceAt(30, 10, 9.f), 0.f, 1e-6f);
  EXPECT_THROW(imageEdgesFromMask(100, 79, mask), Error);
}

// A photograph's texture (the road's grain in its lower half: smooth at the pixel scale, so the noise estimate stays
// low) must not be outlined: the threshold follows the gradient's texture quantile as well.
TEST(ImageEdges, TextureRaisesTheThresholdAboveTheNoiseFloor) {
  const int w = 320, h = 240;
  std::mt19937 rng(3);
  std::uniform_int_distribution<int> grain(0, 1);
  Image8 im = blank(w, h, 0);
  std::vector<float> tex(static_cast<std::size_t>(w) * h);
  for (auto& t : tex) t = grain(rng) ? 1.f : 0.f;
  // Blobs about 3 px across: box-blur twice, then a few grey levels around 70.
  for (int pass = 0; pass < 2; ++pass) {
    std::vector<float> out(tex.size(), 0.f);
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        float s = 0.f;
        int n = 0;
        for (int dy = -1; dy <= 1; ++dy)
          for (int dx = -1; dx <= 1; ++dx)
            if (x + dx >= 0 && x + dx < w && y + dy >= 0 && y + dy < h) s += tex[(y + dy) * w + x + dx], ++n;
        out[y * w + x] = s / n;
      }
    tex = out;
  }
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      im.data[y * w + x] = static_cast<std::uint8_t>(70 + (y >= h / 2 ? 32 * (tex[y * w + x] - 0.5f) : 0.f) +
                                                     (x >= 200 ? 100 : 0));  // textured road below a flat sky
  ImageEdgeOptions noise_only;
  noise_only.texture_factor = 0.0;
  const ImageEdgeResult grainy = extractImageEdges(im, noise_only);
  ImageEdgeOptions photo;
  photo.texture_factor = 1.5;  // as scenes/real/config.yaml
  const ImageEdgeResult clean = extractImageEdges(im, photo);
  EXPECT_GT(clean.canny_high, grainy.canny_high);
  EXPECT_DOUBLE_EQ(clean.canny_high, 1.5 * clean.gradient_quantile);  // the texture floor is the one in force
  // Noise-only thresholds outline more of the grain; the step at x = 199.5 is found either way.
  EXPECT_LT(double(clean.edges.pixels.size()), 0.8 * double(grainy.edges.pixels.size()));
  std::size_t on_step = 0;
  for (const auto& p : clean.edges.pixels) on_step += std::abs(p.x() - 199.5) <= 2.0 && p.y() < h / 2;
  EXPECT_GE(on_step, static_cast<std::size_t>(0.9 * h / 2));
}

namespace {
double srgbToLinear(double c) { return c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4); }
double linearToSrgb(double l) { return l <= 0.0031308 ? 12.92 * l : 1.055 * std::pow(l, 1.0 / 2.4) - 0.055; }

/// A bar's right limb at x = limb against a background of `bg` grey levels. As the simulator renders
/// a sunlit pole (levels from the open scene), the bar darkens from `inner` to `at_limb` over the last
/// ramp_px, in linear light. Pixels are box-filtered in linear light, then sRGB-encoded.
Image8 barLimb(double limb, double ramp_px, double inner = 166, double at_limb = 141, double bg = 159) {
  Image8 im = blank(160, 40, 0);
  auto radiance = [&](double x) {
    if (x < 40.0 || x >= limb) return srgbToLinear(bg / 255.0);
    const double t = std::clamp((x - (limb - ramp_px)) / ramp_px, 0.0, 1.0);
    return (1 - t) * srgbToLinear(inner / 255.0) + t * srgbToLinear(at_limb / 255.0);
  };
  for (int x = 0; x < im.width; ++x) {
    double sum = 0.0;
    for (int s = 0; s < 200; ++s) sum += radiance(x - 0.5 + (s + 0.5) / 200.0);
    const auto v = static_cast<std::uint8_t>(std::lround(255.0 * linearToSrgb(sum / 200.0)));
    for (int y = 0; y < im.height; ++y) im.data[static_cast<std::size_t>(y) * im.width + x] = v;
  }
  return im;
}

/// Mean sub-pixel x, minus at, of the edge pixels within 2 px of x = at whose gradient rises along +x
/// (the limb's step up to the background, not the ramp's step down inside the bar); 99 if none.
double meanOffset(const ImageEdges& e, double at) {
  double sum = 0.0;
  int n = 0;
  for (std::size_t i = 0; i < e.pixels.size(); ++i) {
    const Eigen::Vector2d& p = e.pixels[i];
    if (std::abs(p.x() - at) < 2.0 && p.y() > 5 && p.y() < 35 && e.normals[i].x() > 0.5f) {
      sum += p.x() - at;
      ++n;
    }
  }
  return n > 0 ? sum / n : 99.0;
}

ImageEdgeOptions limbOptions() {
  ImageEdgeOptions o;
  o.auto_thresholds = false;  // a noise-free image: thresholds low enough for an 18-level step
  o.canny_low = 4;
  o.canny_high = 10;
  o.min_component_px = 10;
  return o;
}
}  // namespace

// A plain step lands within 0.1 px of the silhouette at every sub-pixel phase.
TEST(ImageEdges, SubpixelPositionOfAStep) {
  for (double limb : {100.0, 100.25, 100.5, 100.75}) {
    const double off = meanOffset(extractImageEdges(barLimb(limb, 1.0, 40, 40, 200), limbOptions()).edges, limb);
    EXPECT_LT(std::abs(off), 0.1) << "limb at " << limb;
  }
}

// The shading ramp just inside a low-contrast limb drags the blurred gradient's peak outward, off the
// silhouette (the open scene's poles: 0.7 px). The sub-pixel position is found with less blur than
// the detection uses, which halves that bias.
TEST(ImageEdges, SubpixelPositionOfAShadedLimb) {
  double wide = 0.0, narrow = 0.0;
  int n = 0;
  for (double ramp : {3.0, 5.0})
    for (double limb : {100.0, 100.25, 100.5, 100.75}) {
      const Image8 im = barLimb(limb, ramp);
      ImageEdgeOptions o = limbOptions();
      o.subpixel_blur_sigma_px = -1.0;  // the detection's blur, 1 px
      const double w = meanOffset(extractImageEdges(im, o).edges, limb);
      o.subpixel_blur_sigma_px = ImageEdgeOptions{}.subpixel_blur_sigma_px;
      const double d = meanOffset(extractImageEdges(im, o).edges, limb);
      ASSERT_LT(std::abs(w), 2.0) << "no limb edge found: ramp " << ramp << " px, limb at " << limb;
      ASSERT_LT(std::abs(d), 2.0) << "no limb edge found: ramp " << ramp << " px, limb at " << limb;
      wide += std::abs(w);
      narrow += std::abs(d);
      ++n;
    }
  wide /= n;
  narrow /= n;
  std::printf("shaded limb: mean offset %.3f px with the detection's blur, %.3f px with the default\n", wide, narrow);
  EXPECT_LT(narrow, 0.45);
  EXPECT_LT(narrow, 0.7 * wide);
  ImageEdgeOptions bad;
  bad.subpixel_blur_sigma_px = 25.0;
  EXPECT_THROW(extractImageEdges(barLimb(100.0, 3.0), bad), Error);
}
