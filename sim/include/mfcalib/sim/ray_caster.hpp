#pragma once
// What the LiDAR simulator needs from geometry: batched closest hits and the reflectivity at a hit.
// sim::Scene (Embree, glTF) is the real implementation (SceneRayCaster below); tests may provide
// analytic geometry (planes, rectangles) to check the simulator against closed-form answers.
#include <cstddef>

#include "mfcalib/sim/scene.hpp"

namespace mfcalib::sim {

class RayCaster {
 public:
  virtual ~RayCaster() = default;
  /// Closest hits of `count` rays (thread-safe; called concurrently from worker threads).
  virtual void intersect(const Ray* rays, Hit* hits, std::size_t count) const = 0;
  /// Diffuse reflectivity in [0, 1] at a hit; *retro set for retroreflective materials.
  virtual float reflectivity(const Hit& hit, bool* retro) const = 0;
  /// reflectivity() of `count` hits into rho[k] and retro[k] (one call per pulse, not per sub-ray).
  virtual void reflectivities(const Hit* hits, std::size_t count, float* rho, bool* retro) const {
    for (std::size_t k = 0; k < count; ++k) rho[k] = reflectivity(hits[k], &retro[k]);
  }
};

/// The Embree scene as a RayCaster.
class SceneRayCaster : public RayCaster {
 public:
  explicit SceneRayCaster(const Scene& scene) : scene_(scene) {}
  void intersect(const Ray* rays, Hit* hits, std::size_t count) const override {
    scene_.intersect(rays, hits, count);
  }
  float reflectivity(const Hit& hit, bool* retro) const override { return scene_.reflectivity(hit, retro); }
  void reflectivities(const Hit* hits, std::size_t count, float* rho, bool* retro) const override {
    scene_.reflectivities(hits, count, rho, retro);
  }

 private:
  const Scene& scene_;
};

}  // namespace mfcalib::sim
