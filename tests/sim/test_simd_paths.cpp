// The simulator's packed (SSE2) evaluations give the bits of their scalar definitions, so that a
// capture does not depend on how its arithmetic is grouped: the waveform's exponentials
// (sim/src/lidar/echo_math.hpp, private to the simulator, included here by path), the sub-ray
// directions of BeamSampler::directions against d + tan(a_v) v + tan(a_h) h, normalised, the
// packet's unit directions and normals (sim/src/scene/unit_lanes.hpp) against Eigen's, and the
// texture filter on linear texels against the one through the sRGB table.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <random>
#include <vector>

#include "../sim/src/lidar/echo_math.hpp"
#include "../sim/src/scene/internal.hpp"
#include "../sim/src/scene/unit_lanes.hpp"
#include "mfcalib/core/lidar_model.hpp"
#include "mfcalib/sim/beam.hpp"

using namespace mfcalib;
using namespace mfcalib::sim;

namespace {

bool sameBits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }
bool sameBits(float a, float b) { return std::memcmp(&a, &b, sizeof a) == 0; }

/// The arguments the echo evaluates: 0, tiny, the unimodal range, the far tail, past 700, NaN.
std::vector<double> arguments() {
  std::vector<double> a = {0.0, -0.0, 1e-300, 1e-17, -1e-17, 0.5, 1.1, 20.0, 699.999, 700.0, 1e6,
                           std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity()};
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (int i = 0; i < 20000; ++i) a.push_back(std::pow(10.0, -12.0 + 15.0 * unit(rng)));  // 1e-12 .. 1e3
  for (int i = 0; i < 2000; ++i) a.push_back(1.1 * unit(rng));
  return a;
}

}  // namespace

TEST(SimdPaths, ExpNegPairsGiveTheScalarBits) {
  const std::vector<double> a = arguments();
  int checked = 0;
  for (std::size_t i = 0; i + 1 < a.size(); ++i) {
    const detail::Pair v = detail::expNeg2(detail::makePair(a[i], a[i + 1]));
    ASSERT_TRUE(sameBits(detail::lowOf(v), detail::expNeg(a[i]))) << "a = " << a[i];
    ASSERT_TRUE(sameBits(detail::highOf(v), detail::expNeg(a[i + 1]))) << "a = " << a[i + 1];
    ++checked;
  }
  EXPECT_GT(checked, 20000);
  // And the values are exp(-a) (the polynomials' accuracy, to a few units in the last place).
  for (double x : {0.0, 1e-9, 0.3, 1.0, 7.5, 50.0, 600.0})
    EXPECT_NEAR(detail::expNeg(x), std::exp(-x), 1e-15 * std::exp(-x)) << x;
  EXPECT_EQ(detail::expNeg(700.0), 0.0);
  EXPECT_EQ(detail::expNeg(std::numeric_limits<double>::quiet_NaN()), 0.0);
}

TEST(SimdPaths, ExpNegPolyPairsGiveTheScalarBits) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> unit(-1.1, 1.1);
  for (int degree = 0; degree <= detail::kMaxDegree; ++degree) {
    for (int i = 0; i < 500; ++i) {
      const double a0 = unit(rng), a1 = unit(rng);
      const detail::Pair v = detail::expNegPoly2(detail::makePair(a0, a1), degree);
      ASSERT_TRUE(sameBits(detail::lowOf(v), detail::expNegPoly(a0, degree))) << degree << " " << a0;
      ASSERT_TRUE(sameBits(detail::highOf(v), detail::expNegPoly(a1, degree))) << degree << " " << a1;
    }
  }
}

TEST(SimdPaths, SubRayDirectionsAreTheScalarExpression) {
  const LidarModel& avia = lidarModel("avia");
  for (int n : {1, 7, 32, 256}) {
    BeamSamplingOptions o;
    o.sub_rays = n;
    o.rim_share = n == 256 ? 0.5 : 0.0;
    const BeamSampler sampler(avia.beam, o);
    std::vector<Eigen::Vector3d> dirs(static_cast<std::size_t>(n));
    std::vector<double> weights(static_cast<std::size_t>(n));
    std::vector<SubRayOffset> offs(static_cast<std::size_t>(n));
    std::mt19937_64 rng(11);
    std::normal_distribution<double> normal;
    for (std::uint64_t pulse = 0; pulse < 200; ++pulse) {
      const Eigen::Vector3d d = Eigen::Vector3d(1.0 + std::abs(normal(rng)), normal(rng), normal(rng)).normalized();
      sampler.directions(d, 1, pulse, dirs.data(), weights.data());
      sampler.offsets(1, pulse, offs.data());
      Eigen::Vector3d v, h;
      sampler.axes(d, &v, &h);
      for (int i = 0; i < n; ++i) {
        // beam.cpp's smallTan: x + x^3 / 3 + 2 x^5 / 15 below 0.05 rad.
        const auto tan = [](double x) {
          if (std::abs(x) > 0.05) return std::tan(x);
          const double x2 = x * x;
          return x * (1.0 + x2 * (1.0 / 3.0 + x2 * (2.0 / 15.0)));
        };
        const Eigen::Vector3d expected =
            (d + tan(offs[static_cast<std::size_t>(i)].along_vertical) * v +
             tan(offs[static_cast<std::size_t>(i)].along_horizontal) * h)
                .normalized();
        const Eigen::Vector3d& got = dirs[static_cast<std::size_t>(i)];
        for (int c = 0; c < 3; ++c)
          ASSERT_TRUE(sameBits(got[c], expected[c])) << "n " << n << " pulse " << pulse << " sub-ray " << i;
        ASSERT_EQ(weights[static_cast<std::size_t>(i)], offs[static_cast<std::size_t>(i)].weight);
      }
    }
  }
}

TEST(SimdPaths, InterleavedPolynomialsGiveTheScalarBits) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> unit(-1.1, 1.1);
  for (int degree = 0; degree <= detail::kMaxDegree; ++degree) {
    for (int i = 0; i < 200; ++i) {
      double a[8];
      for (double& x : a) x = unit(rng);
      detail::Pair in[4], out[4];
      for (int l = 0; l < 4; ++l) in[l] = detail::makePair(a[2 * l], a[2 * l + 1]);
      detail::expNegPolyN(in, degree, out);
      for (int l = 0; l < 4; ++l) {
        ASSERT_TRUE(sameBits(detail::lowOf(out[l]), detail::expNegPoly(a[2 * l], degree))) << degree;
        ASSERT_TRUE(sameBits(detail::highOf(out[l]), detail::expNegPoly(a[2 * l + 1], degree))) << degree;
      }
    }
  }
}

TEST(SimdPaths, PacketUnitVectorsAreEigens) {
  std::mt19937_64 rng(13);
  std::normal_distribution<float> normal;
  std::uniform_real_distribution<float> exponent(-20.0f, 20.0f);
  int checked = 0;
  for (int packet = 0; packet < 2000; ++packet) {
    alignas(16) float x[16], y[16], z[16], n2[16];
    Eigen::Vector3f v[16];
    for (int k = 0; k < 16; ++k) {
      // Unit-ish directions (the simulator's) and vectors of any scale (Embree's normals).
      const float scale = packet % 2 == 0 ? 1.0f : std::pow(2.0f, exponent(rng));
      v[k] = Eigen::Vector3f(normal(rng), normal(rng), normal(rng)) * scale;
      if (k == 5) v[k] = Eigen::Vector3f::Zero();
      x[k] = v[k].x();
      y[k] = v[k].y();
      z[k] = v[k].z();
    }
    detail::normaliseLanes(x, y, z, n2);
    for (int k = 0; k < 16; ++k) {
      ASSERT_TRUE(sameBits(n2[k], v[k].squaredNorm())) << packet << " " << k;
      if (!(n2[k] > 0.0f) || !std::isfinite(n2[k])) continue;
      const Eigen::Vector3f unit = v[k] / std::sqrt(v[k].squaredNorm());
      ASSERT_TRUE(sameBits(x[k], unit.x()) && sameBits(y[k], unit.y()) && sameBits(z[k], unit.z()))
          << packet << " " << k;
      ++checked;
    }
  }
  EXPECT_GT(checked, 25000);
}

TEST(SimdPaths, LinearTexelFilterIsTheSrgbTables) {
  detail::Texture t;
  t.width = 5;
  t.height = 3;
  std::mt19937_64 rng(17);
  for (int i = 0; i < t.width * t.height * 4; ++i) t.rgba.push_back(static_cast<std::uint8_t>(rng() & 255u));
  detail::Texture packed = t;
  packed.linear = detail::linearTexels(t);
  ASSERT_EQ(packed.linear.size(), static_cast<std::size_t>(4 * t.width * t.height));
  std::uniform_real_distribution<float> uv(-2.5f, 2.5f);
  for (detail::Wrap wrap : {detail::Wrap::kRepeat, detail::Wrap::kClamp, detail::Wrap::kMirror}) {
    t.wrap_s = t.wrap_t = packed.wrap_s = packed.wrap_t = wrap;
    for (int i = 0; i < 5000; ++i) {
      const Eigen::Vector2f at(uv(rng), uv(rng));
      const Eigen::Vector3f a = detail::sampleTexture(t, at), b = detail::sampleTexture(packed, at);
      for (int c = 0; c < 3; ++c) ASSERT_TRUE(sameBits(a[c], b[c])) << at.transpose() << " channel " << c;
    }
  }
}
