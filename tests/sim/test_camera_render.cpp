// Camera rendering against analytic answers: a textured edge lands where CameraModel::project puts
// it (each model), depth equals the plane's analytic depth, the shading follows the light model,
// and the image does not depend on the thread count.
#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <cmath>

#include "gltf_test_util.hpp"
#include "mfcalib/core/camera_model.hpp"
#include "mfcalib/core/error.hpp"
#include "mfcalib/sim/camera_render.hpp"
#include "mfcalib/sim/scene.hpp"

namespace {

using mfcalib::CameraModel;
using mfcalib::DistortionModel;
using mfcalib::sim::CameraRenderOptions;
using mfcalib::sim::CameraRenderResult;
using mfcalib::sim::Scene;
using mfcalib::test::GltfBuilder;
using mfcalib::test::quadMesh;
namespace fs = std::filesystem;

CameraModel makeCamera(DistortionModel model) {
  CameraModel c;
  c.width = 320;
  c.height = 240;
  c.fx = c.fy = 300.0;
  c.cx = 160.3;
  c.cy = 120.7;
  c.model = model;
  switch (model) {
    case DistortionModel::kNone: break;
    case DistortionModel::kPlumbBob: c.distortion = {-0.25, 0.08, 0.001, -0.0008, -0.01}; break;
    case DistortionModel::kRationalPolynomial:
      c.distortion = {0.2, -0.05, 0.0008, 0.0005, 0.01, 0.45, -0.02, 0.015};
      break;
    case DistortionModel::kEquidistant:
      c.fx = c.fy = 150.0;
      c.distortion = {0.02, -0.01, 0.003, -0.0005};
      break;
  }
  c.check();
  return c;
}

Eigen::Isometry3d cameraPose() {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(0.4, Eigen::Vector3d(0.2, 1.0, -0.3).normalized()).toRotationMatrix();
  T.translation() = Eigen::Vector3d(0.7, 1.6, -0.4);
  return T;
}

/// A 30 x 30 m plane at camera z = 3 m, black for camera x < 0.6 m and white beyond; the node's
/// transform places it in the world so that the camera pose matters.
fs::path edgeScene(const Eigen::Isometry3d& T_world_camera) {
  const fs::path dir = mfcalib::test::testDir("camera_edge");
  GltfBuilder b;
  const int w = 2000;  // texels across 30 m: 1.5 cm each
  std::vector<uint8_t> rgba(static_cast<size_t>(w) * 4, 255);
  for (int i = 0; i < w / 2; ++i) rgba[4 * i] = rgba[4 * i + 1] = rgba[4 * i + 2] = 0;
  const int mat = b.addMaterial({1, 1, 1, 1}, b.addTexture(w, 1, rgba));
  // u runs along camera x: x = -14.4 + 30 u, so u = 0.5 is x = 0.6.
  b.addNode("board", b.addMesh(quadMesh({-14.4f, -15.0f, 3.0f}, {30, 0, 0}, {0, 30, 0}, mat)), T_world_camera);
  b.addRig(T_world_camera, T_world_camera);
  b.write(dir / "edge.glb");
  return dir / "edge.glb";
}

CameraRenderOptions flatLight() {
  CameraRenderOptions o;
  o.sun_irradiance = 0.0;
  o.ambient = 1.0;
  o.ambient_gradient.setZero();  // uniform ambient: exact expected values
  o.sky_color = Eigen::Vector3d::Zero();
  o.exposure = 0.8;
  o.noise = false;
  o.channels = 1;
  return o;
}

/// The u at which the 3D line (0.6, Y, 3) crosses image row v (bisection on Y; the image of the
/// line is monotonic in Y for these models).
double projectedEdgeU(const CameraModel& c, double v) {
  double lo = -4.0, hi = 4.0;
  for (int it = 0; it < 200; ++it) {
    const double mid = 0.5 * (lo + hi);
    (c.project(Eigen::Vector3d(0.6, mid, 3.0)).y() < v ? lo : hi) = mid;
  }
  return c.project(Eigen::Vector3d(0.6, 0.5 * (lo + hi), 3.0)).x();
}

class CameraEdge : public ::testing::TestWithParam<DistortionModel> {};

TEST_P(CameraEdge, TexturedEdgeWhereTheModelProjectsIt) {
  const CameraModel cam = makeCamera(GetParam());
  const Eigen::Isometry3d T = cameraPose();
  const Scene scene = Scene::load(edgeScene(T));
  const CameraRenderOptions opt = flatLight();
  const CameraRenderResult r = mfcalib::sim::renderCamera(scene, cam, T, opt);
  ASSERT_EQ(r.width, 320);
  double max_err = 0.0, sum_err = 0.0;
  int rows = 0;
  for (int y = 10; y < cam.height - 10; y += 10) {
    const double u0 = projectedEdgeU(cam, y);
    const int a = static_cast<int>(std::floor(u0)) - 6, b = a + 13;
    ASSERT_GE(a, 0);
    ASSERT_LT(b, cam.width);
    // Area method: for a box-filtered step (black left, white right) sum(1 - v) = e - (a - 0.5).
    double e = a - 0.5;
    for (int x = a; x <= b; ++x) e += 1.0 - r.linear[static_cast<size_t>(y) * r.width + x] / opt.exposure;
    const double err = std::abs(e - u0);
    max_err = std::max(max_err, err);
    sum_err += err;
    ++rows;
  }
  ASSERT_GT(rows, 15);
  EXPECT_LT(max_err, 0.5) << mfcalib::distortionModelName(GetParam());
  EXPECT_LT(sum_err / rows, 0.1) << mfcalib::distortionModelName(GetParam());
  std::printf("%s: edge error mean %.3f px, max %.3f px over %d rows\n",
              mfcalib::distortionModelName(GetParam()).c_str(), sum_err / rows, max_err, rows);
}

INSTANTIATE_TEST_SUITE_P(Models, CameraEdge,
                         ::testing::Values(DistortionModel::kNone, DistortionModel::kPlumbBob,
                                           DistortionModel::kRationalPolynomial, DistortionModel::kEquidistant),
                         [](const auto& info) { return mfcalib::distortionModelName(info.param); });

TEST(CameraRender, DepthEqualsAnalyticPlaneDepth) {
  // A tilted plane n . X = d in the camera frame; depth along the optical axis at a pixel is
  // z = d r_z / (n . r) for the pixel's exact unit ray r (double-precision unproject).
  const fs::path dir = mfcalib::test::testDir("camera_depth");
  const Eigen::Vector3d n = Eigen::Vector3d(0.3, -0.2, -1.0).normalized();
  const double d = -2.5;
  Eigen::Isometry3d T_plane = Eigen::Isometry3d::Identity();  // plane frame: z along n, through n*d
  T_plane.linear() = Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), n).toRotationMatrix();
  T_plane.translation() = n * d;
  const Eigen::Isometry3d T = cameraPose();
  GltfBuilder b;
  b.addNode("tilted", b.addMesh(quadMesh({-20, -20, 0}, {40, 0, 0}, {0, 40, 0})), T * T_plane);
  b.addRig(T, T);
  b.write(dir / "tilted.gltf");
  const Scene scene = Scene::load(dir / "tilted.gltf");
  for (DistortionModel m : {DistortionModel::kPlumbBob, DistortionModel::kEquidistant}) {
    const CameraModel cam = makeCamera(m);
    CameraRenderOptions opt = flatLight();
    opt.samples_per_pixel = 1;
    const mfcalib::sim::CameraRayTable table(cam);
    EXPECT_LT(table.invalidPixels(), static_cast<size_t>(cam.width * cam.height / 20));
    const CameraRenderResult r = mfcalib::sim::renderCamera(scene, table, T, opt);
    EXPECT_EQ(r.invalid_pixels, table.invalidPixels());
    double max_rel = 0.0;
    int checked = 0;
    for (int y = 0; y < cam.height; y += 7) {
      for (int x = 0; x < cam.width; x += 7) {
        Eigen::Vector3d ray;
        if (!table.pixelValid(x, y)) {  // outside the model's valid region: no ground truth
          EXPECT_EQ(r.depth.data[static_cast<size_t>(y) * r.width + x], 0.0f);
          continue;
        }
        ASSERT_TRUE(cam.unproject(Eigen::Vector2d(x, y), &ray));
        const double denom = n.dot(ray.normalized());
        const float depth = r.depth.data[static_cast<size_t>(y) * r.width + x];
        if (std::abs(denom) < 0.1) continue;  // grazing: float rounding is amplified
        const double expected = d * ray.normalized().z() / denom;
        if (expected <= 0.0) continue;  // the plane is behind this ray
        const Eigen::Vector3d on_plane = T_plane.inverse() * (ray.normalized() * (expected / ray.normalized().z()));
        if (on_plane.head<2>().cwiseAbs().maxCoeff() > 19.0) continue;  // beyond the 40 m square
        ASSERT_GT(depth, 0.0f) << x << "," << y;
        max_rel = std::max(max_rel, std::abs(depth - expected) / expected);
        EXPECT_EQ(r.object_id.data[static_cast<size_t>(y) * r.width + x], 1.0f);
        ++checked;
      }
    }
    EXPECT_GT(checked, 500);
    EXPECT_LT(max_rel, 5e-6) << mfcalib::distortionModelName(m);
  }
}

/// Camera at the world origin looking down +z (computer-vision frame = world frame), a grey plane
/// at z = 3 and a small occluder at z = 2 whose shadow (sun along (1, 0, -1)) covers the centre.
fs::path shadowScene() {
  const fs::path dir = mfcalib::test::testDir("camera_shadow");
  GltfBuilder b;
  const int grey = b.addMaterial({0.5, 0.5, 0.5, 1});
  b.addNode("wall", b.addMesh(quadMesh({-10, -10, 3}, {20, 0, 0}, {0, 20, 0}, grey)));
  b.addNode("occluder", b.addMesh(quadMesh({0.5f, -0.5f, 2}, {1, 0, 0}, {0, 1, 0}, grey)));
  b.addRig(Eigen::Isometry3d::Identity(), Eigen::Isometry3d::Identity());
  b.write(dir / "shadow.glb");
  return dir / "shadow.glb";
}

TEST(CameraRender, SunShadowAmbientAndSky) {
  const Scene scene = Scene::load(shadowScene());
  CameraModel cam = makeCamera(DistortionModel::kNone);
  cam.cx = 160.0;
  cam.cy = 120.0;
  cam.check();
  CameraRenderOptions opt;
  opt.sun_direction = Eigen::Vector3d(1, 0, -1);
  opt.sun_irradiance = 0.8;
  opt.ambient = 0.3;
  opt.ambient_gradient.setZero();
  opt.exposure = 0.9;
  opt.noise = false;
  opt.channels = 3;
  opt.gamma = 1.0;  // linear encoding
  const CameraRenderResult r = mfcalib::sim::renderCamera(scene, cam, Eigen::Isometry3d::Identity(), opt);
  auto at = [&](int x, int y) { return r.linear[(static_cast<size_t>(y) * r.width + x) * 3]; };
  // Centre pixel: the wall at (0, 0, 3), in the occluder's shadow: ambient only.
  EXPECT_NEAR(at(160, 120), 0.9 * 0.5 * 0.3, 1e-5);
  // Wall at x = -1.5 m (u = 160 - 150): lit, cos = 1/sqrt(2).
  EXPECT_NEAR(at(10, 120), 0.9 * 0.5 * (0.3 + 0.8 / std::sqrt(2.0)), 1e-5);
  // The occluder itself (x = 1 m at z = 2: u = 310) faces the camera and the sun: lit.
  EXPECT_NEAR(at(310, 120), 0.9 * 0.5 * (0.3 + 0.8 / std::sqrt(2.0)), 1e-5);
  EXPECT_EQ(r.object_id.data[120 * 320 + 310], 2.0f);
  EXPECT_NEAR(r.depth.data[120 * 320 + 310], 2.0f, 1e-5f);
  EXPECT_GT(r.shadow_rays, 0u);
  EXPECT_EQ(r.primary_rays, 320u * 240u * 17u);  // 16 samples + the ground-truth centre ray
  // 8-bit encoding of the linear value (gamma 1).
  EXPECT_EQ(r.image8.data[(120 * 320 + 10) * 3], static_cast<uint8_t>(std::lround(at(10, 120) * 255.0)));
}

TEST(CameraRender, SameSeedSameImageWithOneAndTwoThreads) {
  const Scene scene = Scene::load(shadowScene());
  const CameraModel cam = makeCamera(DistortionModel::kRationalPolynomial);
  CameraRenderOptions opt;  // defaults: sun, shadows, noise on
  opt.seed = 42;
  opt.sun_direction = Eigen::Vector3d(1, 0.3, -1);
  CameraRenderResult one, two, other;
  {
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, 1);
    one = mfcalib::sim::renderCamera(scene, cam, Eigen::Isometry3d::Identity(), opt);
  }
  {
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, 2);
    two = mfcalib::sim::renderCamera(scene, cam, Eigen::Isometry3d::Identity(), opt);
  }
  EXPECT_EQ(one.image8.data, two.image8.data);
  EXPECT_EQ(one.image16, two.image16);
  EXPECT_EQ(one.linear, two.linear);
  opt.seed = 43;
  other = mfcalib::sim::renderCamera(scene, cam, Eigen::Isometry3d::Identity(), opt);
  EXPECT_NE(one.image16, other.image16);
  // The noise is there and has about the configured spread: shot noise on a flat ambient patch.
  double mean = 0.0, var = 0.0;
  const int n = 40;
  for (int i = 0; i < n; ++i) mean += one.linear[(static_cast<size_t>(200 + i) * 320 + 40) * 3];
  mean /= n;
  for (int i = 0; i < n; ++i) var += std::pow(one.linear[(static_cast<size_t>(200 + i) * 320 + 40) * 3] - mean, 2);
  const double sigma = std::sqrt(var / (n - 1));
  const double expected = std::sqrt(mean * opt.full_well + opt.read_noise * opt.read_noise) / opt.full_well;
  EXPECT_GT(sigma, 0.5 * expected);
  EXPECT_LT(sigma, 2.0 * expected);
}

TEST(CameraRender, OptionsAreChecked) {
  CameraRenderOptions o;
  EXPECT_NO_THROW(o.check());
  o.samples_per_pixel = 0;
  EXPECT_THROW(o.check(), mfcalib::Error);
  o = CameraRenderOptions{};
  o.channels = 2;
  EXPECT_THROW(o.check(), mfcalib::Error);
  o = CameraRenderOptions{};
  o.sun_direction = Eigen::Vector3d::Zero();
  EXPECT_THROW(o.check(), mfcalib::Error);
}

}  // namespace
