// Camera models: agreement with OpenCV's projectPoints / fisheye::projectPoints, round trips,
// valid region, templated (Jet-like) use, and the checks on bad parameters.
#include <gtest/gtest.h>

#include <opencv2/calib3d.hpp>
#include <random>

#include "mfcalib/core/camera_model.hpp"
#include "mfcalib/core/error.hpp"

using namespace mfcalib;

namespace {

CameraModel makeCamera(DistortionModel m) {
  CameraModel c;
  c.width = 1280;
  c.height = 1024;
  c.fx = 1100.5;
  c.fy = 1098.25;
  c.cx = 641.3;
  c.cy = 509.7;
  c.model = m;
  switch (m) {
    case DistortionModel::kNone: break;
    case DistortionModel::kPlumbBob: c.distortion = {-0.12, 0.08, 0.0012, -0.0008, -0.02}; break;
    case DistortionModel::kRationalPolynomial:
      c.distortion = {0.35, -0.12, 0.0011, -0.0007, 0.01, 0.62, -0.05, 0.02};
      break;
    case DistortionModel::kEquidistant:
      c.fx = c.fy = 420.0;
      c.distortion = {0.03, -0.012, 0.004, -0.0007};
      break;
  }
  c.check();
  return c;
}

// Random points in front of the camera, within `half_fov_rad` of the axis, at 0.5-50 m.
std::vector<Eigen::Vector3d> randomPoints(std::mt19937_64& rng, int n, double half_fov_rad) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<Eigen::Vector3d> pts;
  while (static_cast<int>(pts.size()) < n) {
    const double theta = half_fov_rad * std::sqrt(u(rng));
    const double phi = 2 * M_PI * u(rng);
    const double range = 0.5 + 49.5 * u(rng);
    pts.emplace_back(range * std::sin(theta) * std::cos(phi), range * std::sin(theta) * std::sin(phi),
                     range * std::cos(theta));
  }
  return pts;
}

std::vector<cv::Point2d> opencvProject(const CameraModel& c, const std::vector<Eigen::Vector3d>& pts) {
  std::vector<cv::Point3d> obj;
  for (const auto& p : pts) obj.emplace_back(p.x(), p.y(), p.z());
  cv::Matx33d K(c.fx, 0, c.cx, 0, c.fy, c.cy, 0, 0, 1);
  std::vector<cv::Point2d> img;
  const cv::Vec3d rvec(0, 0, 0), tvec(0, 0, 0);
  if (c.model == DistortionModel::kEquidistant) {
    cv::fisheye::projectPoints(obj, img, rvec, tvec, K, cv::Vec4d(c.distortion.data()));
  } else {
    cv::projectPoints(obj, rvec, tvec, K, c.distortion, img);
  }
  return img;
}

class CameraModelTest : public ::testing::TestWithParam<DistortionModel> {};

}  // namespace

TEST_P(CameraModelTest, AgreesWithOpenCV) {
  const CameraModel cam = makeCamera(GetParam());
  std::mt19937_64 rng(7);
  const double half_fov = GetParam() == DistortionModel::kEquidistant ? 1.3 : 0.6;
  const auto pts = randomPoints(rng, 2000, half_fov);
  const auto ref = opencvProject(cam, pts);
  double worst = 0;
  for (size_t i = 0; i < pts.size(); ++i) {
    bool ok = false;
    const Eigen::Vector2d uv = cam.project(pts[i], &ok);
    ASSERT_TRUE(ok);
    worst = std::max(worst, (uv - Eigen::Vector2d(ref[i].x, ref[i].y)).norm());
  }
  EXPECT_LT(worst, 1e-6) << distortionModelName(GetParam());
}

TEST_P(CameraModelTest, UnprojectRoundTrip) {
  const CameraModel cam = makeCamera(GetParam());
  std::mt19937_64 rng(8);
  std::uniform_real_distribution<double> ux(0, cam.width - 1), uy(0, cam.height - 1);
  int converged = 0;
  for (int i = 0; i < 2000; ++i) {
    const Eigen::Vector2d uv(ux(rng), uy(rng));
    Eigen::Vector3d ray;
    if (!cam.unproject(uv, &ray)) continue;
    ++converged;
    EXPECT_NEAR(ray.norm(), 1.0, 1e-12);
    bool ok = false;
    const Eigen::Vector2d back = cam.project(Eigen::Vector3d(3.7 * ray), &ok);
    ASSERT_TRUE(ok);
    EXPECT_LT((back - uv).norm(), 1e-6);
  }
  // Every pixel of these (realistic) models lies in the invertible region.
  EXPECT_EQ(converged, 2000);
}

TEST_P(CameraModelTest, ProjectUnprojectRoundTripFromPoints) {
  const CameraModel cam = makeCamera(GetParam());
  std::mt19937_64 rng(9);
  for (const auto& p : randomPoints(rng, 500, 0.5)) {
    if (!cam.inValidRegion(p)) continue;
    const Eigen::Vector2d uv = cam.project(p);
    Eigen::Vector3d ray;
    ASSERT_TRUE(cam.unproject(uv, &ray));
    EXPECT_LT((ray - p.normalized()).norm(), 1e-9);
  }
}

TEST_P(CameraModelTest, TemplatedOnScalar) {
  // The same template evaluated in long double agrees with double: nothing in the projection is
  // hard-wired to double, which is what Ceres' Jet needs.
  const CameraModel cam = makeCamera(GetParam());
  const long double P[3] = {0.4L, -0.3L, 2.5L};
  long double uv[2];
  ASSERT_TRUE(cam.project(P, uv));
  const Eigen::Vector2d ref = cam.project(Eigen::Vector3d(0.4, -0.3, 2.5));
  EXPECT_NEAR(static_cast<double>(uv[0]), ref.x(), 1e-9);
  EXPECT_NEAR(static_cast<double>(uv[1]), ref.y(), 1e-9);
}

INSTANTIATE_TEST_SUITE_P(AllModels, CameraModelTest,
                         ::testing::Values(DistortionModel::kNone, DistortionModel::kPlumbBob,
                                           DistortionModel::kRationalPolynomial, DistortionModel::kEquidistant),
                         [](const auto& info) { return distortionModelName(info.param); });

TEST(CameraModel, ValidRegion) {
  CameraModel cam = makeCamera(DistortionModel::kPlumbBob);
  EXPECT_TRUE(cam.inValidRegion({0, 0, 5}));
  EXPECT_FALSE(cam.inValidRegion({0, 0, -5}));      // behind
  EXPECT_FALSE(cam.inValidRegion({50, 0, 1}));      // far outside the image
  bool ok = true;
  cam.project(Eigen::Vector3d(0, 0, -1), &ok);
  EXPECT_FALSE(ok);
  // Strong barrel distortion folds over: beyond the fold the model is not invertible.
  cam.distortion = {-0.5, 0.0, 0.0, 0.0, 0.0};
  cam.check();
  // r (1 - 0.5 r^2) peaks at r = sqrt(2/3).
  EXPECT_NEAR(cam.max_valid_radius, std::sqrt(2.0 / 3.0), 1e-3);
  EXPECT_FALSE(cam.inValidRegion({0.9, 0, 1.0}));
  // Fisheye: points beside the camera are still valid (theta > 90 deg is representable).
  CameraModel fe = makeCamera(DistortionModel::kEquidistant);
  fe.width = fe.height = 4000;
  fe.cx = fe.cy = 2000;
  fe.check();
  EXPECT_TRUE(fe.inValidRegion({1.0, 0.0, 0.05}));
}

TEST(CameraModel, CheckRejectsBadParameters) {
  CameraModel cam = makeCamera(DistortionModel::kPlumbBob);
  cam.distortion.pop_back();
  EXPECT_THROW(cam.check(), Error);
  cam = makeCamera(DistortionModel::kNone);
  cam.fx = 0;
  EXPECT_THROW(cam.check(), Error);
  cam = makeCamera(DistortionModel::kNone);
  cam.width = 0;
  EXPECT_THROW(cam.check(), Error);
  cam = makeCamera(DistortionModel::kNone);
  cam.cx = std::nan("");
  EXPECT_THROW(cam.check(), Error);
  EXPECT_THROW(parseDistortionModel("fancy"), Error);
  EXPECT_EQ(parseDistortionModel("radtan"), DistortionModel::kPlumbBob);
}

#include <ceres/jet.h>

TEST_P(CameraModelTest, JetDerivativesMatchFiniteDifferences) {
  // What Ceres' autodiff will see: d(uv)/dP through the full model.
  const CameraModel cam = makeCamera(GetParam());
  using Jet = ceres::Jet<double, 3>;
  const Eigen::Vector3d P0(0.7, -0.4, 3.0);
  Jet P[3] = {Jet(P0.x(), 0), Jet(P0.y(), 1), Jet(P0.z(), 2)};
  Jet uv[2];
  ASSERT_TRUE(cam.project(P, uv));
  for (int j = 0; j < 3; ++j) {
    Eigen::Vector3d dp = Eigen::Vector3d::Zero();
    dp[j] = 1e-6;
    const Eigen::Vector2d fd = (cam.project(Eigen::Vector3d(P0 + dp)) - cam.project(Eigen::Vector3d(P0 - dp))) / 2e-6;
    EXPECT_NEAR(uv[0].v[j], fd.x(), 1e-4);
    EXPECT_NEAR(uv[1].v[j], fd.y(), 1e-4);
  }
}
