// SceneBuilder: boxes, rooms, cylinders, quads and decals as world-space triangle meshes, with the
// candidate feature edges each one creates. Edge metadata is kept here, at the source, because the
// generator knows exactly which box edges, pole contours and painted boundaries it made; the edge
// analysis (edges.cpp) then decides what each one is from the sensor's point of view.
#include <algorithm>
#include <cmath>

#include "mfcalib/core/error.hpp"
#include "scene_generator/internal.hpp"

namespace mfcalib::sim::gen {
namespace {

Eigen::Vector3f f3(const Eigen::Vector3d& v) { return v.cast<float>(); }

/// Liang-Barsky clip of a 2D segment to [0,ru] x [0,rv]; false when nothing is left.
bool clipSegment(Eigen::Vector2d* a, Eigen::Vector2d* b, double ru, double rv) {
  double t0 = 0.0, t1 = 1.0;
  const Eigen::Vector2d d = *b - *a;
  const double p[4] = {-d.x(), d.x(), -d.y(), d.y()};
  const double q[4] = {a->x(), ru - a->x(), a->y(), rv - a->y()};
  for (int i = 0; i < 4; ++i) {
    if (std::abs(p[i]) < 1e-15) {
      if (q[i] < 0) return false;
      continue;
    }
    const double t = q[i] / p[i];
    if (p[i] < 0) t0 = std::max(t0, t);
    else t1 = std::min(t1, t);
  }
  if (t0 >= t1 - 1e-9) return false;
  const Eigen::Vector2d a0 = *a;
  *a = a0 + t0 * d;
  *b = a0 + t1 * d;
  return true;
}

}  // namespace

int SceneBuilder::addTexture(TextureArt art) {
  s_->textures.push_back(std::move(art.texture));
  tex_edges_.push_back(std::move(art.edges));
  return static_cast<int>(s_->textures.size()) - 1;
}

int SceneBuilder::addMaterial(const std::string& name, const Rgb& color, int texture, double reflectivity,
                              bool retro) {
  GenMaterial m;
  m.name = name;
  const Rgb c = vary_.on() ? vary_.tint(color, 0.10) : color;
  m.base_color = Eigen::Vector3d(srgbToLinear(c.x()), srgbToLinear(c.y()), srgbToLinear(c.z()));
  m.texture = texture;
  const double tex_lum = texture >= 0 ? s_->textures[static_cast<size_t>(texture)].mean_luminance : 1.0;
  // The loader scales the texel's luminance by the texture's mean (scene/material.cpp), so the
  // value written is the surface's mean reflectivity as it is.
  m.lidar_reflectivity = reflectivity < 0.0 ? kFromTexture : std::clamp(reflectivity, 0.0, 1.0);
  m.retroreflective = retro;
  const double lin = 0.2126 * m.base_color.x() + 0.7152 * m.base_color.y() + 0.0722 * m.base_color.z();
  m.luminance = linearToSrgb(lin * tex_lum);
  s_->materials.push_back(m);
  return static_cast<int>(s_->materials.size()) - 1;
}

int SceneBuilder::addMesh(GenMesh mesh) {
  if (mesh.material < 0 || static_cast<size_t>(mesh.material) >= s_->materials.size())
    throw Error("scene generator: mesh '" + mesh.name + "' has no valid material");
  s_->meshes.push_back(std::move(mesh));
  return static_cast<int>(s_->meshes.size()) - 1;
}

void SceneBuilder::addQuadTris(GenMesh* m, const std::array<Eigen::Vector3d, 4>& p,
                               const std::array<Eigen::Vector2d, 4>& uv) {
  // p in order top-left, top-right, bottom-right, bottom-left as seen from the front; the front
  // normal is (p3 - p0) x (p1 - p0) (down x right), and triangles are wound counter-clockwise.
  const Eigen::Vector3d n = (p[3] - p[0]).cross(p[1] - p[0]).normalized();
  const auto base = static_cast<std::uint32_t>(m->positions.size());
  for (int i = 0; i < 4; ++i) {
    m->positions.push_back(f3(p[static_cast<size_t>(i)]));
    m->normals.push_back(f3(n));
    m->uvs.push_back(uv[static_cast<size_t>(i)].cast<float>());
  }
  for (std::uint32_t k : {0u, 3u, 2u, 0u, 2u, 1u}) m->indices.push_back(base + k);
}

void SceneBuilder::geometricEdge(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double width, int mesh) {
  FeatureEdge e;
  e.kind = FeatureEdge::Kind::kGeometric;
  e.a = a;
  e.b = b;
  e.feature_width = width;
  e.mesh = mesh;
  s_->edges.push_back(e);
}

void SceneBuilder::textureEdge(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& n,
                               double contrast, int mesh) {
  FeatureEdge e;
  e.kind = FeatureEdge::Kind::kTexture;
  e.a = a;
  e.b = b;
  e.normal = n;
  e.contrast = contrast;
  e.mesh = mesh;
  s_->edges.push_back(e);
}

int SceneBuilder::box(const std::string& name, const Eigen::Vector3d& c, const Eigen::Vector3d& h, int material,
                      double yaw, double tile_m) {
  const Eigen::Vector3d ex(std::cos(yaw), 0.0, -std::sin(yaw)), ey(0.0, 1.0, 0.0), ez(std::sin(yaw), 0.0, std::cos(yaw));
  const Eigen::Vector3d ax[3] = {ex, ey, ez};
  GenMesh m;
  m.name = name;
  m.material = material;
  // Each face: outward normal axis k with sign s; u axis and v (down) axis chosen so down x right = out.
  struct Face { int k; double s; Eigen::Vector3d U, V; double hu, hv; };
  const Face faces[6] = {
      {2, +1, ex, -ey, h.x(), h.y()}, {2, -1, -ex, -ey, h.x(), h.y()},  // front (+z) / back
      {0, +1, -ez, -ey, h.z(), h.y()}, {0, -1, ez, -ey, h.z(), h.y()},  // right (+x) / left
      {1, +1, ex, ez, h.x(), h.z()},  {1, -1, ex, -ez, h.x(), h.z()},   // top / bottom
  };
  const double hk[3] = {h.x(), h.y(), h.z()};
  for (const Face& f : faces) {
    const Eigen::Vector3d fc = c + f.s * hk[f.k] * ax[f.k];
    const std::array<Eigen::Vector3d, 4> p = {fc - f.hu * f.U - f.hv * f.V, fc + f.hu * f.U - f.hv * f.V,
                                              fc + f.hu * f.U + f.hv * f.V, fc - f.hu * f.U + f.hv * f.V};
    const double su = tile_m > 0 ? 2 * f.hu / tile_m : 1.0, sv = tile_m > 0 ? 2 * f.hv / tile_m : 1.0;
    addQuadTris(&m, p, {Eigen::Vector2d(0, 0), Eigen::Vector2d(su, 0), Eigen::Vector2d(su, sv), Eigen::Vector2d(0, sv)});
  }
  const int id = addMesh(std::move(m));
  // 12 edges: along axis k, at the four sign combinations of the other two axes.
  for (int k = 0; k < 3; ++k) {
    const int i = (k + 1) % 3, j = (k + 2) % 3;
    const double width = 2.0 * std::min(hk[i], hk[j]);
    for (double si : {-1.0, 1.0})
      for (double sj : {-1.0, 1.0}) {
        const Eigen::Vector3d mid = c + si * hk[i] * ax[i] + sj * hk[j] * ax[j];
        geometricEdge(mid - hk[k] * ax[k], mid + hk[k] * ax[k], width, id);
      }
  }
  return id;
}

void SceneBuilder::room(const std::string& name, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, int floor,
                        int walls, int ceiling, double tile_m) {
  const Eigen::Vector3d d = hi - lo;
  auto face = [&](const std::string& n, int mat, const Eigen::Vector3d& o, const Eigen::Vector3d& U,
                  const Eigen::Vector3d& V) { quad(name + "_" + n, o, U, V, mat, tile_m); };
  // Seen from inside: floor (normal up), ceiling (down), walls (normals inwards).
  face("floor", floor, {lo.x(), lo.y(), lo.z()}, {d.x(), 0, 0}, {0, 0, d.z()});
  face("ceiling", ceiling, {lo.x(), hi.y(), hi.z()}, {d.x(), 0, 0}, {0, 0, -d.z()});
  face("wall_far", walls, {lo.x(), hi.y(), lo.z()}, {d.x(), 0, 0}, {0, -d.y(), 0});
  face("wall_near", walls, {hi.x(), hi.y(), hi.z()}, {-d.x(), 0, 0}, {0, -d.y(), 0});
  face("wall_left", walls, {lo.x(), hi.y(), hi.z()}, {0, 0, -d.z()}, {0, -d.y(), 0});
  face("wall_right", walls, {hi.x(), hi.y(), lo.z()}, {0, 0, d.z()}, {0, -d.y(), 0});
  const int id = static_cast<int>(s_->meshes.size()) - 1;
  const double w[3] = {d.x(), d.y(), d.z()};
  for (int k = 0; k < 3; ++k) {
    const int i = (k + 1) % 3, j = (k + 2) % 3;
    for (int si = 0; si < 2; ++si)
      for (int sj = 0; sj < 2; ++sj) {
        Eigen::Vector3d a = lo, b = lo;
        a[i] = b[i] = si ? hi[i] : lo[i];
        a[j] = b[j] = sj ? hi[j] : lo[j];
        b[k] = hi[k];
        geometricEdge(a, b, std::min(w[i], w[j]), id);
      }
  }
}

int SceneBuilder::cylinder(const std::string& name, const Eigen::Vector3d& a, const Eigen::Vector3d& b, double r,
                           int material, int segments) {
  const Eigen::Vector3d d = (b - a).normalized();
  const Eigen::Vector3d up(0, 1, 0);
  const Eigen::Vector3d e1 = std::abs(d.y()) < 0.9 ? up.cross(d).normalized() : Eigen::Vector3d(1, 0, 0);
  const Eigen::Vector3d e2 = d.cross(e1);
  GenMesh m;
  m.name = name;
  m.material = material;
  auto push = [&](const Eigen::Vector3d& p, const Eigen::Vector3d& n, const Eigen::Vector2d& uv) {
    m.positions.push_back(f3(p));
    m.normals.push_back(f3(n));
    m.uvs.push_back(uv.cast<float>());
    return static_cast<std::uint32_t>(m.positions.size() - 1);
  };
  // Side: smooth radial normals; u around, v along.
  for (int i = 0; i <= segments; ++i) {
    const double t = 2.0 * M_PI * i / segments;
    const Eigen::Vector3d radial = std::cos(t) * e1 + std::sin(t) * e2;
    push(a + r * radial, radial, {static_cast<double>(i) / segments, 1.0});
    push(b + r * radial, radial, {static_cast<double>(i) / segments, 0.0});
  }
  for (int i = 0; i < segments; ++i) {
    const auto k = static_cast<std::uint32_t>(2 * i);
    for (std::uint32_t q : {k, k + 2, k + 3, k, k + 3, k + 1}) m.indices.push_back(q);
  }
  // Caps: planar UVs (u along e1, v against e2) so a disc sign shows its texture upright.
  for (int cap = 0; cap < 2; ++cap) {
    const Eigen::Vector3d cc = cap ? b : a, n = cap ? d : Eigen::Vector3d(-d);
    const std::uint32_t centre = push(cc, n, {0.5, 0.5});
    for (int i = 0; i <= segments; ++i) {
      const double t = 2.0 * M_PI * i / segments;
      push(cc + r * (std::cos(t) * e1 + std::sin(t) * e2), n, {0.5 + 0.5 * std::cos(t), 0.5 - 0.5 * std::sin(t)});
    }
    for (int i = 0; i < segments; ++i) {
      const auto k = centre + 1 + static_cast<std::uint32_t>(i);
      if (cap) for (std::uint32_t q : {centre, k, k + 1}) m.indices.push_back(q);
      else for (std::uint32_t q : {centre, k + 1, k}) m.indices.push_back(q);
    }
  }
  const int id = addMesh(std::move(m));
  FeatureEdge e;
  e.kind = FeatureEdge::Kind::kContour;
  e.a = a;
  e.b = b;
  e.radius = r;
  e.feature_width = 2.0 * r;
  e.mesh = id;
  s_->edges.push_back(e);
  return id;
}

void SceneBuilder::mapTextureEdges(int mesh, int texture, const Eigen::Vector3d& o, const Eigen::Vector3d& U,
                                   const Eigen::Vector3d& V, double ru, double rv, const Eigen::Vector3d& n,
                                   double contrast_scale) {
  if (texture < 0) return;
  for (int tj = 0; tj < static_cast<int>(std::ceil(rv)); ++tj)
    for (int ti = 0; ti < static_cast<int>(std::ceil(ru)); ++ti)
      for (const UvSegment& s : textureEdges(texture)) {
        Eigen::Vector2d a = s.a + Eigen::Vector2d(ti, tj), b = s.b + Eigen::Vector2d(ti, tj);
        if (!clipSegment(&a, &b, ru, rv)) continue;
        textureEdge(o + a.x() / ru * U + a.y() / rv * V, o + b.x() / ru * U + b.y() / rv * V, n,
                    s.contrast * contrast_scale, mesh);
      }
}

int SceneBuilder::quad(const std::string& name, const Eigen::Vector3d& o, const Eigen::Vector3d& U,
                       const Eigen::Vector3d& V, int material, double tile_m, bool texture_edges) {
  GenMesh m;
  m.name = name;
  m.material = material;
  const double ru = tile_m > 0 ? U.norm() / tile_m : 1.0, rv = tile_m > 0 ? V.norm() / tile_m : 1.0;
  addQuadTris(&m, {o, o + U, o + U + V, o + V},
              {Eigen::Vector2d(0, 0), Eigen::Vector2d(ru, 0), Eigen::Vector2d(ru, rv), Eigen::Vector2d(0, rv)});
  const int id = addMesh(std::move(m));
  if (texture_edges) {
    const GenMaterial& mat = s_->materials[static_cast<size_t>(material)];
    mapTextureEdges(id, mat.texture, o, U, V, ru, rv, V.cross(U).normalized(), 1.0);
  }
  return id;
}

int SceneBuilder::decal(const std::string& name, const Eigen::Vector3d& o, const Eigen::Vector3d& U,
                        const Eigen::Vector3d& V, int material, double surface_luma, bool inner, double lift) {
  const Eigen::Vector3d n = V.cross(U).normalized();
  const Eigen::Vector3d o2 = o + lift * n;
  const int id = quad(name, o2, U, V, material, 0.0, false);
  const GenMaterial& mat = s_->materials[static_cast<size_t>(material)];
  // Outline contrast: the decal's border texels (or its flat colour) against the surface.
  double border = mat.luminance;
  if (mat.texture >= 0) {
    const Image8& img = s_->textures[static_cast<size_t>(mat.texture)].image;
    double sum = 0.0;
    int count = 0;
    for (int x = 0; x < img.width; ++x)
      for (int y : {1, img.height - 2}) {
        sum += srgbLuma(Rgb(img.at(x, y, 0), img.at(x, y, 1), img.at(x, y, 2)) / 255.0);
        ++count;
      }
    for (int y = 0; y < img.height; ++y)
      for (int x : {1, img.width - 2}) {
        sum += srgbLuma(Rgb(img.at(x, y, 0), img.at(x, y, 1), img.at(x, y, 2)) / 255.0);
        ++count;
      }
    const double factor = 0.2126 * mat.base_color.x() + 0.7152 * mat.base_color.y() + 0.0722 * mat.base_color.z();
    border = linearToSrgb(srgbToLinear(sum / count) * factor);
  }
  const double contrast = std::abs(border - surface_luma);
  const Eigen::Vector3d p[4] = {o2, o2 + U, o2 + U + V, o2 + V};
  for (int i = 0; i < 4; ++i) textureEdge(p[i], p[(i + 1) % 4], n, contrast, id);
  if (inner) mapTextureEdges(id, mat.texture, o2, U, V, 1.0, 1.0, n, 1.0);
  return id;
}

int SceneBuilder::groundLine(const std::string& name, double x0, double f0, double x1, double f1, double width,
                             int material, double ground_luma, double y) {
  const Eigen::Vector3d a = at(x0, y, f0), b = at(x1, y, f1);
  const Eigen::Vector3d d = (b - a).normalized();
  // Across the strip: chosen so that V x U (the decal's front normal) points up.
  const Eigen::Vector3d e(d.z(), 0.0, -d.x());
  return decal(name, a - 0.5 * width * e, width * e, b - a, material, ground_luma, false, 0.005);
}

void placeRig(GeneratedScene* s, const Eigen::Vector3d& position, double pitch_deg, double yaw_deg) {
  const GeneratorRig& rig = s->options.rig;
  Eigen::Matrix3d R0;  // LiDAR axes in the world: x forward = -z, y left = -x, z up = +y
  R0.col(0) = Eigen::Vector3d(0, 0, -1);
  R0.col(1) = Eigen::Vector3d(-1, 0, 0);
  R0.col(2) = Eigen::Vector3d(0, 1, 0);
  const double pitch = pitch_deg + rig.tilt_offset_deg;
  const Eigen::Matrix3d R = Eigen::AngleAxisd(yaw_deg * M_PI / 180.0, Eigen::Vector3d::UnitY()).toRotationMatrix() *
                            Eigen::AngleAxisd(pitch * M_PI / 180.0, Eigen::Vector3d::UnitX()).toRotationMatrix() * R0;
  s->T_world_lidar = makeIsometry(R, position + Eigen::Vector3d(0.0, rig.height_offset_m, 0.0));
  // Camera (computer-vision axes) in the LiDAR frame: z_cv = x_L, x_cv = -y_L, y_cv = -z_L, then the
  // mounting rotation and the offset.
  Eigen::Matrix3d R_lidar_cv0;
  R_lidar_cv0.col(0) = Eigen::Vector3d(0, -1, 0);
  R_lidar_cv0.col(1) = Eigen::Vector3d(0, 0, -1);
  R_lidar_cv0.col(2) = Eigen::Vector3d(1, 0, 0);
  const Eigen::Matrix3d R_mount = so3Exp(rig.mount_rotation_deg * (M_PI / 180.0));
  const Isometry3d T_lidar_camera = makeIsometry(R_lidar_cv0 * R_mount, rig.camera_in_lidar_m);
  s->T_world_camera = s->T_world_lidar * T_lidar_camera;
  s->image_width = rig.image_width;
  s->image_height = rig.image_height;
  s->camera_fx = rig.camera_fx;
}

}  // namespace mfcalib::sim::gen
