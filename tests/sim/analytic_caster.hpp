#pragma once
// Analytic geometry for LiDAR tests: rectangles with exact ray intersection and per-rectangle
// reflectivity, so the simulator can be checked against closed-form footprint formulas without
// Embree's float precision or a glTF file in the way.
#include <Eigen/Geometry>
#include <vector>

#include "mfcalib/sim/ray_caster.hpp"

namespace mfcalib::test {

struct Rect {
  Eigen::Vector3d center;
  Eigen::Vector3d u, v;  ///< unit in-plane axes
  double half_u = 1e6, half_v = 1e6;
  float reflectivity = 0.5f;
  bool retro = false;
  std::uint32_t object_id = 1;
};

class AnalyticCaster : public sim::RayCaster {
 public:
  std::vector<Rect> rects;

  void intersect(const sim::Ray* rays, sim::Hit* hits, std::size_t count) const override {
    for (std::size_t i = 0; i < count; ++i) {
      const Eigen::Vector3d o = rays[i].origin.cast<double>();
      const Eigen::Vector3d d = rays[i].direction.cast<double>().normalized();
      sim::Hit best;
      double best_t = rays[i].tfar;
      for (std::size_t k = 0; k < rects.size(); ++k) {
        const Rect& r = rects[k];
        const Eigen::Vector3d n = r.u.cross(r.v);
        const double dn = d.dot(n);
        if (std::abs(dn) < 1e-12) continue;
        const double t = (r.center - o).dot(n) / dn;
        if (!(t > rays[i].tnear && t < best_t)) continue;
        const Eigen::Vector3d p = o + t * d - r.center;
        if (std::abs(p.dot(r.u)) > r.half_u || std::abs(p.dot(r.v)) > r.half_v) continue;
        best_t = t;
        best.hit = true;
        best.distance = static_cast<float>(t);
        best.normal = (dn < 0 ? n : Eigen::Vector3d(-n)).cast<float>();
        best.object_id = r.object_id;
        best.material_id = static_cast<std::uint32_t>(k);
      }
      hits[i] = best;
    }
  }
  float reflectivity(const sim::Hit& hit, bool* retro) const override {
    const Rect& r = rects[hit.material_id];
    if (retro) *retro = r.retro;
    return r.reflectivity;
  }
};

/// A plane x = distance facing the LiDAR at the origin (LiDAR frame = world frame in the tests),
/// optionally limited to one side of an edge: `keep` (+-1) selects y > 0 / y < 0 (vertical edge,
/// `horizontal_edge` false) or z > 0 / z < 0 (horizontal edge), with the edge through the x axis.
inline Rect wall(double distance, float reflectivity, std::uint32_t id, int keep = 0, bool horizontal_edge = false) {
  Rect r;
  r.center = {distance, 0.0, 0.0};
  r.u = Eigen::Vector3d::UnitY();
  r.v = Eigen::Vector3d::UnitZ();
  r.reflectivity = reflectivity;
  r.object_id = id;
  if (keep != 0) {
    const double big = 1e3;
    if (horizontal_edge) {
      r.center.z() = keep * big;
      r.half_v = big;
    } else {
      r.center.y() = keep * big;
      r.half_u = big;
    }
  }
  return r;
}

/// A box's top edge seen from above: a front face at x = x_front (facing the LiDAR, reaching
/// 2 half_height down from z_top) and a top face from there to x_front + depth at height z_top,
/// whose far edge is the silhouette; both `half_width` to each side, object 1.
inline std::vector<Rect> boxTopEdge(double x_front, double depth, double z_top, double half_height, float reflectivity,
                                    double half_width = 20.0) {
  Rect front;
  front.center = {x_front, 0.0, z_top - half_height};
  front.u = Eigen::Vector3d::UnitY();
  front.v = Eigen::Vector3d::UnitZ();
  front.half_u = half_width;
  front.half_v = half_height;
  front.reflectivity = reflectivity;
  Rect top;
  top.center = {x_front + 0.5 * depth, 0.0, z_top};
  top.u = Eigen::Vector3d::UnitX();
  top.v = Eigen::Vector3d::UnitY();
  top.half_u = 0.5 * depth;
  top.half_v = half_width;
  top.reflectivity = reflectivity;
  return {front, top};
}

/// The open scene's crate as the LiDAR sees it from 0.86 m above its lid: a front face at 18 m
/// (reflectivity 0.5, 49 m tall below the lid, 40 m wide) and the lid, 1 m deep, at grazing
/// incidence (cos 0.046), whose far edge at x = 19 m, z = -0.86 m is the silhouette; object 1,
/// sky behind. Its inflation hangs on the few sub-rays left on the dim lid (beam study, edge
/// refinement).
inline std::vector<Rect> grazingLidCrate() { return boxTopEdge(18.0, 1.0, -0.86, 24.57, 0.5f); }

}  // namespace mfcalib::test
