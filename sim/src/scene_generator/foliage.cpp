// Foliage as leaf cards: small quads at random positions and orientations inside an ellipsoid.
// A crown made of one closed mesh (the box the facade's tree uses) returns like a wall; real foliage
// lets part of a footprint through to the branches and what lies behind, so one pulse sees several
// surfaces at several ranges (mixed returns, bleeding points). Cards reproduce that: their density
// sets how much of a beam gets through, and the gaps between them are what a LiDAR sees as clutter.
#include <cmath>

#include "scene_generator/internal.hpp"

namespace mfcalib::sim::gen {

int SceneBuilder::foliage(const std::string& name, const Eigen::Vector3d& centre, const Eigen::Vector3d& radii,
                          int cards, double card_m, int material, Rng& rng) {
  GenMesh m;
  m.name = name;
  m.material = material;
  for (int i = 0; i < cards; ++i) {
    // A point inside the unit ball by rejection (at most a few draws), then stretched.
    Eigen::Vector3d p;
    do {
      p = Eigen::Vector3d(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1));
    } while (p.squaredNorm() > 1.0);
    const Eigen::Vector3d c = centre + p.cwiseProduct(radii);
    // A random unit normal and a random direction in the card's plane.
    Eigen::Vector3d n;
    do {
      n = Eigen::Vector3d(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1));
    } while (n.squaredNorm() > 1.0 || n.squaredNorm() < 1e-4);
    n.normalize();
    const Eigen::Vector3d helper = std::abs(n.y()) < 0.9 ? Eigen::Vector3d::UnitY() : Eigen::Vector3d::UnitX();
    const Eigen::Vector3d e1 = n.cross(helper).normalized(), e2 = n.cross(e1);
    const double t = rng.uniform(0.0, M_PI);
    const double s = 0.5 * card_m * rng.uniform(0.6, 1.4);
    const Eigen::Vector3d u = s * (std::cos(t) * e1 + std::sin(t) * e2), v = s * (-std::sin(t) * e1 + std::cos(t) * e2);
    // Texture: each card shows a random patch of the foliage tile.
    const Eigen::Vector2d uv0(rng.uniform(0.0, 0.7), rng.uniform(0.0, 0.7));
    const double du = 0.3;
    addQuadTris(&m, {c - u - v, c + u - v, c + u + v, c - u + v},
                {uv0, uv0 + Eigen::Vector2d(du, 0), uv0 + Eigen::Vector2d(du, du), uv0 + Eigen::Vector2d(0, du)});
  }
  return addMesh(std::move(m));
}

}  // namespace mfcalib::sim::gen
