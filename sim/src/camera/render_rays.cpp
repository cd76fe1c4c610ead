// The camera's ray table (inverse model at the pixel corners), the render options' validation and
// the writers of a rendered image and its ground truth.
#include <tbb/parallel_for.h>

#include <cmath>

#include "mfcalib/core/error.hpp"
#include "mfcalib/sim/camera_render.hpp"

namespace mfcalib::sim {

void CameraRenderOptions::check() const {
  auto fail = [](const std::string& what) { throw Error("camera render options: " + what); };
  if (samples_per_pixel < 1 || samples_per_pixel > 4096) fail("samples_per_pixel must be in [1, 4096]");
  if (!sun_direction.allFinite() || sun_direction.norm() < 1e-12) fail("sun_direction must be a non-zero vector");
  if (!(sun_irradiance >= 0.0) || !std::isfinite(sun_irradiance)) fail("sun_irradiance must be >= 0");
  if (!(ambient >= 0.0) || !std::isfinite(ambient)) fail("ambient must be >= 0");
  if (!sky_color.allFinite() || (sky_color.array() < 0.0).any()) fail("sky_color must be >= 0");
  if (!(exposure > 0.0) || !std::isfinite(exposure)) fail("exposure must be > 0");
  if (!(full_well > 0.0) || !std::isfinite(full_well)) fail("full_well must be > 0 electrons");
  if (!(read_noise >= 0.0) || !std::isfinite(read_noise)) fail("read_noise must be >= 0 electrons");
  if (!(gamma >= 0.0) || !std::isfinite(gamma)) fail("gamma must be 0 (sRGB) or > 0");
  if (channels != 1 && channels != 3) fail("channels must be 1 (grey) or 3 (RGB)");
}

CameraRayTable::CameraRayTable(const CameraModel& camera) : width_(camera.width), height_(camera.height) {
  if (width_ <= 0 || height_ <= 0) throw Error("camera ray table: the camera model has no image size");
  const int cw = width_ + 1, ch = height_ + 1;
  corners_.assign(static_cast<size_t>(cw) * ch, Eigen::Vector3f::Zero());
  std::vector<std::uint8_t> corner_ok(corners_.size(), 0);
  // Corner (i, j) sits at pixel coordinates (i - 0.5, j - 0.5): pixel centres are integers (OpenCV).
  tbb::parallel_for(0, ch, [&](int j) {
    for (int i = 0; i < cw; ++i) {
      Eigen::Vector3d r;
      const size_t k = static_cast<size_t>(j) * cw + i;
      if (camera.unproject(Eigen::Vector2d(i - 0.5, j - 0.5), &r) && r.allFinite()) {
        corners_[k] = r.normalized().cast<float>();
        corner_ok[k] = 1;
      }
    }
  });
  // The centre ray of a pixel, solved with project() (cheap) rather than unproject(): start from the
  // blend of the four corner rays and correct with the corner table's local Jacobian (d ray / d
  // pixel) until the ray projects onto the pixel centre within 1e-9 px (2-3 steps for smooth
  // models); unproject() when that does not converge.
  auto exactCentreRay = [&](int x, int y, size_t k, size_t stride, Eigen::Vector3d* out) {
    const Eigen::Vector3d c00 = corners_[k].cast<double>(), c10 = corners_[k + 1].cast<double>();
    const Eigen::Vector3d c01 = corners_[k + stride].cast<double>(), c11 = corners_[k + stride + 1].cast<double>();
    const Eigen::Vector3d du = 0.5 * ((c10 - c00) + (c11 - c01)), dv = 0.5 * ((c01 - c00) + (c11 - c10));
    Eigen::Vector3d r = (0.25 * (c00 + c10 + c01 + c11)).normalized();
    const Eigen::Vector2d target(x, y);
    for (int it = 0; it < 6; ++it) {
      bool ok = false;
      const Eigen::Vector2d err = camera.project(r, &ok) - target;
      if (!ok) break;
      if (err.norm() < 1e-9) {
        *out = r;
        return true;
      }
      r = (r - du * err.x() - dv * err.y()).normalized();
    }
    if (!camera.unproject(target, out) || !out->allFinite()) return false;
    out->normalize();
    return true;
  };
  valid_.assign(static_cast<size_t>(width_) * height_, 0);
  centres_.assign(valid_.size(), Eigen::Vector3f::Zero());
  tbb::parallel_for(0, height_, [&](int y) {
    for (int x = 0; x < width_; ++x) {
      const size_t k = static_cast<size_t>(y) * cw + x;
      const size_t p = static_cast<size_t>(y) * width_ + x;
      bool ok = corner_ok[k] && corner_ok[k + 1] && corner_ok[k + cw] && corner_ok[k + cw + 1];
      Eigen::Vector3d r;
      ok = ok && exactCentreRay(x, y, k, static_cast<size_t>(cw), &r);
      if (ok) centres_[p] = r.cast<float>();
      valid_[p] = ok ? 1 : 0;
    }
  });
  for (std::uint8_t v : valid_) invalid_ += v == 0 ? 1 : 0;
}

Eigen::Vector3f CameraRayTable::ray(int x, int y, float fx, float fy) const {
  const size_t cw = static_cast<size_t>(width_) + 1;
  const size_t k = static_cast<size_t>(y) * cw + static_cast<size_t>(x);
  const Eigen::Vector3f top = (1.0f - fx) * corners_[k] + fx * corners_[k + 1];
  const Eigen::Vector3f bottom = (1.0f - fx) * corners_[k + cw] + fx * corners_[k + cw + 1];
  return ((1.0f - fy) * top + fy * bottom).normalized();
}

void writeCameraRender(const CameraRenderResult& r, const CameraRenderFiles& files) {
  if (!files.image8.empty()) writeImage8(files.image8, r.image8);
  if (!files.image16.empty()) writeImage16(files.image16, r.width, r.height, r.channels, r.image16);
  if (!files.depth.empty()) writeImageF(files.depth, r.depth);
  if (!files.object_id.empty()) writeImageF(files.object_id, r.object_id);
}

}  // namespace mfcalib::sim
