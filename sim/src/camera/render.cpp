// Camera rendering: per pixel, samples_per_pixel stratified sub-pixel rays traced as one coherent
// packet, Lambertian shading with a sun (shadow rays) and an ambient sky, then the sensor (exposure,
// shot and read noise) and the encoding. Rows are spread over TBB threads; every random number comes
// from the pixel's own stream, so the thread count does not change a single bit of the image.
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <memory>
#include <numeric>

#include "mfcalib/sim/camera_render.hpp"

namespace mfcalib::sim {
namespace {

/// Counter-based stream: splitmix64 over a state seeded from (seed, pixel, stream).
class PixelRng {
 public:
  PixelRng(std::uint64_t seed, std::uint64_t pixel, std::uint64_t stream)
      : state_(mix(mix(seed) ^ (pixel * 0x9E3779B97F4A7C15ull + stream))) {}
  std::uint64_t next() {
    state_ += 0x9E3779B97F4A7C15ull;
    return mix(state_);
  }
  float uniform() { return static_cast<float>(next() >> 40) * 0x1p-24f; }  // [0, 1)
  double gaussian() {  // Box-Muller; one value per call keeps the stream layout simple
    const double u1 = (static_cast<double>(next() >> 11) + 1.0) * 0x1p-53;  // (0, 1]
    const double u2 = static_cast<double>(next() >> 11) * 0x1p-53;
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * M_PI * u2);
  }

 private:
  static std::uint64_t mix(std::uint64_t z) {
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  std::uint64_t state_;
};

/// Stratified positions inside the unit pixel: a jittered m x m grid when n = m^2, else a Latin
/// hypercube (n strata on each axis, y strata shuffled).
void stratifiedSamples(int n, PixelRng& rng, std::vector<Eigen::Vector2f>* out) {
  out->resize(static_cast<size_t>(n));
  const int m = static_cast<int>(std::lround(std::sqrt(static_cast<double>(n))));
  if (m * m == n) {
    for (int k = 0; k < n; ++k) {
      (*out)[static_cast<size_t>(k)] = {(static_cast<float>(k % m) + rng.uniform()) / static_cast<float>(m),
                                        (static_cast<float>(k / m) + rng.uniform()) / static_cast<float>(m)};
    }
    return;
  }
  std::vector<int> perm(static_cast<size_t>(n));
  std::iota(perm.begin(), perm.end(), 0);
  for (int k = n - 1; k > 0; --k) std::swap(perm[static_cast<size_t>(k)], perm[rng.next() % static_cast<std::uint64_t>(k + 1)]);
  for (int k = 0; k < n; ++k) {
    (*out)[static_cast<size_t>(k)] = {(static_cast<float>(k) + rng.uniform()) / static_cast<float>(n),
                                      (static_cast<float>(perm[static_cast<size_t>(k)]) + rng.uniform()) / static_cast<float>(n)};
  }
}

inline void setRay(Ray* r, const Eigen::Vector3f& origin, const Eigen::Vector3f& direction) {
  r->origin = origin;
  r->direction = direction;
  r->tnear = 0.0f;
  r->tfar = 1e30f;
}

double encode(double v, double gamma) {
  v = std::clamp(v, 0.0, 1.0);
  if (gamma > 0.0) return std::pow(v, 1.0 / gamma);
  return v <= 0.0031308 ? 12.92 * v : 1.055 * std::pow(v, 1.0 / 2.4) - 0.055;  // sRGB (IEC 61966-2-1)
}

}  // namespace

CameraRenderResult renderCamera(const Scene& scene, const CameraModel& camera, const Isometry3d& T_world_camera,
                                const CameraRenderOptions& options) {
  options.check();
  const auto t0 = std::chrono::steady_clock::now();
  const CameraRayTable table(camera);
  const double table_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  CameraRenderResult r = renderCamera(scene, table, T_world_camera, options);
  r.ray_table_seconds = table_seconds;
  return r;
}

CameraRenderResult renderCamera(const Scene& scene, const CameraRayTable& table, const Isometry3d& T_world_camera,
                                const CameraRenderOptions& options) {
  options.check();
  const auto t0 = std::chrono::steady_clock::now();
  const int W = table.width(), H = table.height(), C = options.channels, spp = options.samples_per_pixel;
  CameraRenderResult r;
  r.width = W;
  r.height = H;
  r.channels = C;
  const size_t npix = static_cast<size_t>(W) * H;
  r.linear.assign(npix * C, 0.0f);
  r.image8 = Image8{W, H, C, std::vector<std::uint8_t>(npix * C, 0)};
  r.image16.assign(npix * C, 0);
  r.depth = ImageF{W, H, 1, std::vector<float>(npix, 0.0f)};
  r.object_id = ImageF{W, H, 1, std::vector<float>(npix, 0.0f)};
  r.invalid_pixels = table.invalidPixels();

  const Eigen::Matrix3f R = T_world_camera.linear().cast<float>();
  const Eigen::Vector3f origin = T_world_camera.translation().cast<float>();
  const Eigen::Vector3f sun = options.sun_direction.normalized().cast<float>();
  const Eigen::Vector3f sky = options.sky_color.cast<float>();
  const bool use_sun = options.sun_irradiance > 0.0;
  const bool trace_shadows = use_sun && options.shadows;
  const float sun_e = static_cast<float>(options.sun_irradiance), amb = static_cast<float>(options.ambient);
  const Eigen::Vector3f amb_gradient = options.ambient_gradient.cast<float>();
  std::atomic<size_t> primary{0}, shadow{0};

  tbb::parallel_for(tbb::blocked_range<int>(0, H, 2), [&](const tbb::blocked_range<int>& rows) {
    std::vector<Ray> rays(static_cast<size_t>(std::max(spp, W)));
    std::vector<Hit> hits(rays.size());
    std::vector<Ray> shadow_rays(static_cast<size_t>(spp));
    std::vector<int> shadow_of(static_cast<size_t>(spp));
    std::unique_ptr<bool[]> blocked(new bool[static_cast<size_t>(spp)]);
    std::vector<Eigen::Vector2f> samples;
    std::vector<Eigen::Vector3f> radiance(static_cast<size_t>(spp)), direct(static_cast<size_t>(spp));
    size_t n_primary = 0, n_shadow = 0;
    for (int y = rows.begin(); y != rows.end(); ++y) {
      // Ground truth: the pixel-centre rays of the row, traced together.
      for (int x = 0; x < W; ++x) {
        // A zero direction makes no query (pixel outside the model's valid region).
        setRay(&rays[static_cast<size_t>(x)], origin,
               table.pixelValid(x, y) ? Eigen::Vector3f(R * table.centreRay(x, y)) : Eigen::Vector3f::Zero());
      }
      scene.intersect(rays.data(), hits.data(), static_cast<size_t>(W));
      n_primary += static_cast<size_t>(W);
      for (int x = 0; x < W; ++x) {
        const Hit& h = hits[static_cast<size_t>(x)];
        if (!h.hit) continue;
        const size_t p = static_cast<size_t>(y) * W + x;
        // Depth along the optical axis: distance x (camera-frame unit ray).z.
        r.depth.data[p] = h.distance * table.centreRay(x, y).z();
        r.object_id.data[p] = static_cast<float>(h.object_id);
      }
      for (int x = 0; x < W; ++x) {
        const size_t p = static_cast<size_t>(y) * W + x;
        if (!table.pixelValid(x, y)) continue;  // outside the model's valid region: black
        PixelRng jitter(options.seed, p, 0);
        stratifiedSamples(spp, jitter, &samples);
        for (int k = 0; k < spp; ++k) {
          const Eigen::Vector2f& f = samples[static_cast<size_t>(k)];
          setRay(&rays[static_cast<size_t>(k)], origin, R * table.ray(x, y, f.x(), f.y()));
        }
        scene.intersect(rays.data(), hits.data(), static_cast<size_t>(spp));
        n_primary += static_cast<size_t>(spp);
        int ns = 0;
        for (int k = 0; k < spp; ++k) {
          const Hit& h = hits[static_cast<size_t>(k)];
          Eigen::Vector3f& L = radiance[static_cast<size_t>(k)];
          if (!h.hit) {
            L = sky;
            continue;
          }
          const Eigen::Vector3f a = scene.albedo(h);
          L = (amb * std::max(0.1f, 1.0f + h.normal.dot(amb_gradient))) * a;
          const float ndl = h.normal.dot(sun);
          if (!use_sun || ndl <= 0.0f) continue;
          if (!trace_shadows) {
            L += (sun_e * ndl) * a;
            continue;
          }
          const Ray& pr = rays[static_cast<size_t>(k)];
          Ray& s = shadow_rays[static_cast<size_t>(ns)];
          const Eigen::Vector3f hit_point = pr.origin + h.distance * pr.direction.normalized();
          setRay(&s, hit_point + h.normal * (1e-4f * std::max(1.0f, h.distance)), sun);  // leave the surface
          shadow_of[static_cast<size_t>(ns)] = k;
          direct[static_cast<size_t>(ns)] = (sun_e * ndl) * a;  // added when the sun is visible
          ++ns;
        }
        if (ns > 0) {
          scene.occluded(shadow_rays.data(), blocked.get(), static_cast<size_t>(ns));
          n_shadow += static_cast<size_t>(ns);
          for (int j = 0; j < ns; ++j) {
            if (!blocked[static_cast<size_t>(j)]) {
              radiance[static_cast<size_t>(shadow_of[static_cast<size_t>(j)])] += direct[static_cast<size_t>(j)];
            }
          }
        }
        Eigen::Vector3f mean = Eigen::Vector3f::Zero();
        for (int k = 0; k < spp; ++k) mean += radiance[static_cast<size_t>(k)];
        mean /= static_cast<float>(spp);
        // Sensor: exposure, Gaussian approximation of Poisson shot noise, read noise, clipping.
        PixelRng noise(options.seed, p, 1);
        float value[3] = {mean.x(), mean.y(), mean.z()};
        if (C == 1) value[0] = 0.2126f * mean.x() + 0.7152f * mean.y() + 0.0722f * mean.z();
        for (int c = 0; c < C; ++c) {
          double s = options.exposure * value[c];
          if (options.noise) {
            const double e = std::max(0.0, s) * options.full_well;
            s = (e + std::sqrt(e) * noise.gaussian() + options.read_noise * noise.gaussian()) / options.full_well;
          }
          s = std::clamp(s, 0.0, 1.0);
          const size_t o = p * C + c;
          r.linear[o] = static_cast<float>(s);
          const double enc = encode(s, options.gamma);
          r.image8.data[o] = static_cast<std::uint8_t>(std::lround(enc * 255.0));
          r.image16[o] = static_cast<std::uint16_t>(std::lround(enc * 65535.0));
        }
      }
    }
    primary += n_primary;
    shadow += n_shadow;
  });
  r.primary_rays = primary.load();
  r.shadow_rays = shadow.load();
  r.render_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  r.rays_per_second = r.render_seconds > 0.0 ? static_cast<double>(r.primary_rays + r.shadow_rays) / r.render_seconds : 0.0;
  return r;
}

}  // namespace mfcalib::sim
