#pragma once
// The camera image of a scene, rendered with Embree through any camera model of the core, with its
// exact ground truth (depth, object ids). Physically plain but honest: Lambertian surfaces lit by a
// sun (with shadow rays) and a uniform sky/ambient term, a box-filtered pixel (stratified
// supersampling), a sensor with exposure, shot and read noise, then sRGB or gamma encoding.
//
// Rays: CameraModel::unproject at the pixel corners (a (W+1) x (H+1) table, computed once per
// camera); a sub-sample's ray is the bilinear blend of its pixel's four corner rays, renormalised.
// The blend's error is second order in the pixel size (about 1e-4 px for the models of the core),
// and it spares ~20 M iterative undistortions per image. A pixel whose corners are not all in the
// model's valid region is left black, with depth and id 0. The ground truth (depth, object id) uses
// a second table of exact pixel-centre rays.
//
// Determinism: each pixel draws its jitter and its noise from streams derived from (seed, pixel
// index), so the image does not depend on the thread count or the tile order.
#include <Eigen/Core>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "mfcalib/core/camera_model.hpp"
#include "mfcalib/core/image_io.hpp"
#include "mfcalib/core/se3.hpp"
#include "mfcalib/sim/scene.hpp"

namespace mfcalib::sim {

struct CameraRenderOptions {
  int samples_per_pixel = 16;  ///< jittered grid when a perfect square, else Latin hypercube
  std::uint64_t seed = 1;      ///< jitter and noise streams derive from (seed, pixel index)

  // Lighting. Radiance of a hit = albedo x (sun_irradiance x max(0, n.s) x visible + ambient), the
  // 1/pi of the Lambertian BRDF folded into the two scales; rays that hit nothing see sky_color.
  Eigen::Vector3d sun_direction = Eigen::Vector3d(0.35, 0.85, 0.40);  ///< towards the sun, world frame
  double sun_irradiance = 1.6;   ///< relative units; 0 = no sun (and no shadow rays)
  double ambient = 0.45;         ///< sky/ambient light on every surface, relative units
  /// Directional part of the ambient light (world frame): a surface with normal n receives
  /// ambient x max(0.1, 1 + g.n). Real indoor light comes from windows and lamps, so faces of one
  /// box differ in brightness and creases show in the image as they do in real photographs; a
  /// uniform ambient would make plane-plane edges invisible to the camera. Zero = uniform.
  Eigen::Vector3d ambient_gradient = Eigen::Vector3d(0.25, 0.35, 0.15);
  Eigen::Vector3d sky_color = Eigen::Vector3d(0.55, 0.70, 0.95);  ///< linear RGB seen by missing rays
  bool shadows = true;           ///< trace shadow rays towards the sun

  // Sensor. signal = exposure x radiance, as a fraction of the full well (clipped to [0, 1]).
  double exposure = 0.6;
  bool noise = true;
  double full_well = 10000.0;  ///< electrons at saturation: shot noise sigma = sqrt(electrons)
  double read_noise = 5.0;     ///< electrons, 1 sigma
  double gamma = 0.0;          ///< 0 = sRGB encoding; > 0: value^(1/gamma); 1 = linear
  int channels = 3;            ///< 3 = RGB, 1 = grey (Rec. 709 luminance of the linear image)

  /// Throws mfcalib::Error naming the bad option.
  void check() const;
};

/// Unit camera-frame rays at the pixel corners, from the inverse camera model.
class CameraRayTable {
 public:
  explicit CameraRayTable(const CameraModel& camera);
  int width() const { return width_; }
  int height() const { return height_; }
  /// False when the pixel's corners are not all in the model's valid region.
  bool pixelValid(int x, int y) const { return valid_[static_cast<size_t>(y) * width_ + x] != 0; }
  /// Ray through (x + fx - 0.5, y + fy - 0.5): fx, fy in [0, 1] inside pixel (x, y). Unit length.
  Eigen::Vector3f ray(int x, int y, float fx, float fy) const;
  /// The exact (unprojected, not blended) unit ray through the pixel centre, for the ground truth.
  const Eigen::Vector3f& centreRay(int x, int y) const { return centres_[static_cast<size_t>(y) * width_ + x]; }
  std::size_t invalidPixels() const { return invalid_; }

 private:
  int width_ = 0, height_ = 0;
  std::vector<Eigen::Vector3f> corners_;  ///< (W+1) x (H+1), row-major
  std::vector<Eigen::Vector3f> centres_;  ///< W x H, row-major
  std::vector<std::uint8_t> valid_;       ///< W x H
  std::size_t invalid_ = 0;
};

struct CameraRenderResult {
  int width = 0, height = 0, channels = 0;
  std::vector<float> linear;           ///< sensor signal in [0, 1] (noise included), before encoding
  Image8 image8;                       ///< encoded, 8 bits
  std::vector<std::uint16_t> image16;  ///< encoded, 16 bits (same layout as linear)
  ImageF depth;      ///< metres along the optical axis (camera z) at the pixel centre; 0 = no hit
  ImageF object_id;  ///< Scene object id at the pixel centre (0 = nothing), as float for EXR
  std::size_t primary_rays = 0, shadow_rays = 0, invalid_pixels = 0;
  double ray_table_seconds = 0.0;  ///< unprojecting the corner table
  double render_seconds = 0.0;     ///< tracing and shading
  double rays_per_second = 0.0;    ///< (primary + shadow + ground-truth rays) / render_seconds
};

/// Renders the scene as seen by `camera` at T_world_camera (computer-vision frame). Parallel (TBB).
CameraRenderResult renderCamera(const Scene& scene, const CameraModel& camera, const Isometry3d& T_world_camera,
                                const CameraRenderOptions& options);
/// Same, with a ray table computed beforehand (several renders through one camera).
CameraRenderResult renderCamera(const Scene& scene, const CameraRayTable& rays, const Isometry3d& T_world_camera,
                                const CameraRenderOptions& options);

/// Output files; an empty path is not written. All writes are atomic.
struct CameraRenderFiles {
  std::filesystem::path image8;     ///< 8-bit PNG (or any format writeImage8 knows)
  std::filesystem::path image16;    ///< 16-bit PNG/TIFF
  std::filesystem::path depth;      ///< float EXR
  std::filesystem::path object_id;  ///< float EXR
};
void writeCameraRender(const CameraRenderResult& result, const CameraRenderFiles& files);

}  // namespace mfcalib::sim
