// Edge mix of a generated scene, from its geometry (no simulation). The candidates come from the
// generator (box edges, room corners, pole contours, painted boundaries); each is sampled, and at
// each sample rays from the LiDAR probe both sides of the edge, perpendicular to the edge and to the
// view ray (Embree on the generated triangles, independent of the glTF loader):
//   - both sides continuous in depth, normals differing by more than crease_angle, and both faces
//     still there a plane patch away  -> crease (convex or concave): the paper's depth-continuous edge;
//   - both sides continuous but a face narrower than the patch -> "narrow" (a step, not counted);
//   - one side continuous, the other a depth jump away or empty -> silhouette (depth-discontinuous);
//   - a painted boundary with enough contrast on a visible surface -> texture (intensity) edge.
// Only samples inside the LiDAR's elliptical field of view, in range, unoccluded from the LiDAR,
// inside the camera image and unoccluded from the camera count: the edges a calibration can use.
#include <embree3/rtcore.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <chrono>
#include <cmath>

#include "mfcalib/core/error.hpp"
#include "scene_generator/internal.hpp"

namespace mfcalib::sim {
namespace {

struct ProbeHit {
  bool hit = false;
  double t = 0.0;
  Eigen::Vector3d n = Eigen::Vector3d::Zero();
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
};

/// Embree over the generated meshes (one geometry per mesh).
class Tracer {
 public:
  explicit Tracer(const GeneratedScene& s) {
    device_ = rtcNewDevice("threads=1");
    if (device_ == nullptr) throw Error("edge analysis: cannot create an Embree device");
    scene_ = rtcNewScene(device_);
    for (const GenMesh& m : s.meshes) {
      RTCGeometry g = rtcNewGeometry(device_, RTC_GEOMETRY_TYPE_TRIANGLE);
      auto* v = static_cast<float*>(rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                                            3 * sizeof(float), m.positions.size()));
      for (size_t i = 0; i < m.positions.size(); ++i)
        for (int k = 0; k < 3; ++k) v[3 * i + static_cast<size_t>(k)] = m.positions[i][k];
      auto* idx = static_cast<unsigned*>(rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                                                 3 * sizeof(unsigned), m.indices.size() / 3));
      for (size_t i = 0; i < m.indices.size(); ++i) idx[i] = m.indices[i];
      rtcCommitGeometry(g);
      rtcAttachGeometry(scene_, g);
      rtcReleaseGeometry(g);
    }
    rtcCommitScene(scene_);
  }
  ~Tracer() {
    rtcReleaseScene(scene_);
    rtcReleaseDevice(device_);
  }
  Tracer(const Tracer&) = delete;
  Tracer& operator=(const Tracer&) = delete;

  ProbeHit cast(const Eigen::Vector3d& o, const Eigen::Vector3d& dir) const {
    const Eigen::Vector3d d = dir.normalized();
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    RTCRayHit rh{};
    rh.ray.org_x = static_cast<float>(o.x());
    rh.ray.org_y = static_cast<float>(o.y());
    rh.ray.org_z = static_cast<float>(o.z());
    rh.ray.dir_x = static_cast<float>(d.x());
    rh.ray.dir_y = static_cast<float>(d.y());
    rh.ray.dir_z = static_cast<float>(d.z());
    rh.ray.tnear = 0.01f;
    rh.ray.tfar = 1e4f;
    rh.ray.mask = 0xFFFFFFFFu;
    rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
    rtcIntersect1(scene_, &ctx, &rh);
    ProbeHit h;
    if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return h;
    h.hit = true;
    h.t = rh.ray.tfar;
    h.n = Eigen::Vector3d(rh.hit.Ng_x, rh.hit.Ng_y, rh.hit.Ng_z).normalized();
    if (h.n.dot(d) > 0) h.n = -h.n;
    h.p = o + h.t * d;
    return h;
  }

 private:
  RTCDevice device_ = nullptr;
  RTCScene scene_ = nullptr;
};

// Order matches SceneEdgeStats::edges (after kNone).
enum class Cls { kNone, kConvex, kConcave, kSilhouette, kNarrow, kTexture };

class Analyzer {
 public:
  Analyzer(const GeneratedScene& s, const EdgeAnalysisOptions& o) : s_(s), o_(o), tracer_(s) {
    lidar_ = s.T_world_lidar.translation();
    cam_ = s.T_world_camera.translation();
  }

  SceneEdgeStats run() {
    Eigen::Matrix<double, 6, 6> A = Eigen::Matrix<double, 6, 6>::Zero();
    for (const FeatureEdge& e : s_.edges) {
      const Eigen::Vector3d d = (e.b - e.a).normalized();
      const double len = (e.b - e.a).norm();
      const int n = std::max(1, static_cast<int>(std::round(len / o_.sample_spacing_m)));
      const double step = len / n;
      // Per edge and class: length and normal matrix, kept only when the class covers at least
      // min_edge_length_m of the edge (single samples at vertices are ambiguous by nature). Painted boundaries always count.
      std::array<double, 5> lengths{};
      std::array<Eigen::Matrix<double, 6, 6>, 5> normal;
      for (auto& M : normal) M.setZero();
      auto count = [&](Cls c, const Eigen::Vector3d& p, const Eigen::Vector3d& dir) {
        if (c == Cls::kNone) return;
        const auto k = static_cast<size_t>(c) - 1;
        lengths[k] += step;
        accumulate(p, dir, step, &normal[k]);
      };
      for (int i = 0; i < n; ++i) {
        const Eigen::Vector3d p = e.a + (i + 0.5) / n * (e.b - e.a);
        ++stats_.samples;
        if (e.kind == FeatureEdge::Kind::kTexture) {
          if (e.contrast >= o_.min_texture_contrast && textureVisible(p, e.normal)) count(Cls::kTexture, p, d);
        } else if (e.kind == FeatureEdge::Kind::kGeometric) {
          count(classify(p, d, e.feature_width), p, d);
        } else {
          contour(e, p, d, count);
        }
      }
      for (size_t k = 0; k < 5; ++k) {
        const bool painted = static_cast<Cls>(k + 1) == Cls::kTexture;  // exact boundaries, no vertex ambiguity
        if (lengths[k] <= 0.0 || (!painted && lengths[k] < o_.min_edge_length_m - 1e-9)) {
          lengths[k] = 0.0;
          continue;
        }
        EdgeClassStats& st = classStats(static_cast<Cls>(k + 1));
        st.length_m += lengths[k];
        ++st.edges;
        if (static_cast<Cls>(k + 1) != Cls::kNarrow) A += normal[k];
      }
      if (o_.per_edge) stats_.edges.push_back(lengths);
    }
    finishConstraint(A);
    return stats_;
  }

 private:
  EdgeClassStats& classStats(Cls c) {
    switch (c) {
      case Cls::kConvex: return stats_.crease_convex;
      case Cls::kConcave: return stats_.crease_concave;
      case Cls::kSilhouette: return stats_.silhouette;
      case Cls::kTexture: return stats_.texture;
      default: return stats_.narrow;
    }
  }

  /// In the LiDAR's field of view and range, and inside the camera image.
  bool inView(const Eigen::Vector3d& p) const {
    const Eigen::Vector3d q = s_.T_world_lidar.inverse() * p;
    const double r = q.norm();
    if (q.x() <= 0 || r < o_.min_range_m || r > o_.max_range_m) return false;
    const double az = std::atan2(q.y(), q.x()), el = std::atan2(q.z(), std::hypot(q.x(), q.y()));
    const double ha = 0.5 * o_.lidar_fov_h_deg * M_PI / 180.0, va = 0.5 * o_.lidar_fov_v_deg * M_PI / 180.0;
    if ((az / ha) * (az / ha) + (el / va) * (el / va) > 1.0) return false;
    const Eigen::Vector3d c = s_.T_world_camera.inverse() * p;
    if (c.z() <= 0.1) return false;
    const double u = s_.camera_fx * c.x() / c.z() + 0.5 * s_.image_width - 0.5;
    const double v = s_.camera_fx * c.y() / c.z() + 0.5 * s_.image_height - 0.5;
    const double m = o_.image_margin_px;
    return u >= m && v >= m && u <= s_.image_width - 1 - m && v <= s_.image_height - 1 - m;
  }

  /// Nothing nearer than p along the ray from `from` (a tolerance for grazing surfaces).
  bool unoccluded(const Eigen::Vector3d& from, const Eigen::Vector3d& p) const {
    const double t = (p - from).norm();
    const ProbeHit h = tracer_.cast(from, p - from);
    return !h.hit || h.t > t - (0.02 + 0.005 * t);
  }

  bool textureVisible(const Eigen::Vector3d& p, const Eigen::Vector3d& n) {
    if (n.dot(lidar_ - p) <= 0 || n.dot(cam_ - p) <= 0 || !inView(p)) return false;
    ++stats_.samples_in_view;
    return unoccluded(lidar_, p) && unoccluded(cam_, p);
  }

  Cls classify(const Eigen::Vector3d& p, const Eigen::Vector3d& d, double width) {
    if (!inView(p)) return Cls::kNone;
    ++stats_.samples_in_view;
    if (!unoccluded(lidar_, p) || !unoccluded(cam_, p)) return Cls::kNone;
    const Eigen::Vector3d v = p - lidar_;
    const double t0 = v.norm();
    Eigen::Vector3d m = v.normalized().cross(d);
    if (m.norm() < 0.2) return Cls::kNone;  // edge nearly along the view ray
    m.normalize();
    const double delta = std::max(0.001, std::min(0.004 * t0, 0.25 * width));
    const double jump = o_.depth_jump_m + o_.depth_jump_per_m * t0;
    ProbeHit h[2];
    bool cont[2];
    for (int s = 0; s < 2; ++s) {
      h[s] = tracer_.cast(lidar_, p + (s ? 1.0 : -1.0) * delta * m - lidar_);
      cont[s] = h[s].hit && std::abs(h[s].t - t0) < jump;
      if (h[s].hit && h[s].t < t0 - jump) return Cls::kNone;  // a foreground right next to it
    }
    if (cont[0] != cont[1]) return Cls::kSilhouette;
    if (!cont[0]) return Cls::kNone;
    if (h[0].n.dot(h[1].n) > std::cos(o_.crease_angle_deg * M_PI / 180.0)) return Cls::kNone;
    // Both faces must extend a plane patch beyond the edge, with the same orientation. The patch is
    // measured on the surface (a plane fit needs area, whatever the viewing angle), so the probe's
    // offset across the view ray shrinks on oblique faces, down to a minimum angular size that
    // still holds enough points.
    const double patch = o_.plane_patch_m + o_.plane_patch_per_m * t0;
    const Eigen::Vector3d view = v.normalized();
    ProbeHit H[2];
    for (int s = 0; s < 2; ++s) {
      // A ray moved by x along m meets the face's plane x * |m - (m.n / v.n) v| away (first order).
      const double vn = std::abs(h[s].n.dot(view)) + 1e-6;
      const double stretch = std::sqrt(1.0 + std::pow(m.dot(h[s].n) / vn, 2));
      const double offset = std::max({patch / stretch, o_.plane_patch_min_rad * t0, 2.0 * delta});
      H[s] = tracer_.cast(lidar_, p + (s ? 1.0 : -1.0) * offset * m - lidar_);
      if (!H[s].hit || H[s].n.dot(h[s].n) < std::cos(10.0 * M_PI / 180.0) ||
          std::abs(H[s].n.dot(H[s].p - h[s].p)) > 0.02 + 0.002 * t0)  // same plane, not a parallel one
        return Cls::kNarrow;
    }
    // Convex when the far patch of one face lies behind the other face's plane.
    return h[0].n.dot(H[1].p - h[0].p) < 0 ? Cls::kConvex : Cls::kConcave;
  }

  template <typename Count>
  void contour(const FeatureEdge& e, const Eigen::Vector3d& c, const Eigen::Vector3d& d, Count& count) {
    // The two contour generators of the cylinder seen from the LiDAR at this station.
    Eigen::Vector3d w = lidar_ - c;
    w -= w.dot(d) * d;
    const double D = w.norm();
    if (D <= e.radius * 1.01) return;
    w /= D;
    const Eigen::Vector3d u = d.cross(w);
    const double a = e.radius / D, b = std::sqrt(1.0 - a * a);
    for (double s : {-1.0, 1.0}) {
      const Eigen::Vector3d p = c + e.radius * (a * w + s * b * u);
      count(classify(p, d, e.feature_width), p, d);
    }
  }

  /// Adds J^T J of the point-to-line image residual at p (edge direction dir) to A.
  void accumulate(const Eigen::Vector3d& p, const Eigen::Vector3d& dir, double w, Eigen::Matrix<double, 6, 6>* A) {
    const Isometry3d T_cw = s_.T_world_camera.inverse();
    const Eigen::Vector3d P = T_cw * p, P2 = T_cw * (p + 0.05 * dir);
    if (P.z() < 0.1 || P2.z() < 0.1) return;
    const Eigen::Vector2d x(P.x() / P.z(), P.y() / P.z()), x2(P2.x() / P2.z(), P2.y() / P2.z());
    if ((x2 - x).norm() < 1e-9) return;
    const Eigen::Vector2d t = (x2 - x).normalized(), nimg(-t.y(), t.x());
    Eigen::Matrix<double, 2, 3> dpi;
    dpi << 1.0 / P.z(), 0.0, -P.x() / (P.z() * P.z()), 0.0, 1.0 / P.z(), -P.y() / (P.z() * P.z());
    Eigen::Matrix<double, 3, 6> dP;
    dP.leftCols<3>() = -skew(P);
    dP.rightCols<3>() = Eigen::Matrix3d::Identity();
    const Eigen::Matrix<double, 1, 6> J = nimg.transpose() * dpi * dP;
    *A += w * J.transpose() * J;
    range_sum_ += P.norm();
    ++range_count_;
  }

  void finishConstraint(const Eigen::Matrix<double, 6, 6>& A) {
    if (range_count_ == 0) return;
    // Translation in units of the mean range, so a metre far away weighs like a radian.
    const double L = range_sum_ / range_count_;
    Eigen::Matrix<double, 6, 6> S = Eigen::Matrix<double, 6, 6>::Identity();
    S.bottomRightCorner<3, 3>() *= L;
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 6, 6>> es(S * A * S);
    const Eigen::Matrix<double, 6, 1> ev = es.eigenvalues().cwiseMax(0.0);
    if (ev(5) <= 0) return;
    stats_.constraint_eigenvalues = ev / ev(5);
    stats_.constrained_dof = 0;
    for (int i = 0; i < 6; ++i) stats_.constrained_dof += stats_.constraint_eigenvalues(i) > 1e-3 ? 1 : 0;
  }

  const GeneratedScene& s_;
  const EdgeAnalysisOptions& o_;
  Tracer tracer_;
  Eigen::Vector3d lidar_, cam_;
  SceneEdgeStats stats_;
  double range_sum_ = 0.0;
  std::size_t range_count_ = 0;
};

}  // namespace

void EdgeAnalysisOptions::check() const {
  auto positive = [](double v, const char* name) {
    if (!(v > 0)) throw Error(std::string("edge analysis: ") + name + " must be positive");
  };
  positive(sample_spacing_m, "sample_spacing_m");
  positive(lidar_fov_h_deg, "lidar_fov_h_deg");
  positive(lidar_fov_v_deg, "lidar_fov_v_deg");
  positive(depth_jump_m, "depth_jump_m");
  positive(plane_patch_m, "plane_patch_m");
  positive(plane_patch_min_rad, "plane_patch_min_rad");
  if (min_edge_length_m < 0) throw Error("edge analysis: min_edge_length_m must not be negative");
  if (!(max_range_m > min_range_m && min_range_m >= 0)) throw Error("edge analysis: need 0 <= min_range_m < max_range_m");
  if (!(crease_angle_deg > 0 && crease_angle_deg < 90)) throw Error("edge analysis: crease_angle_deg must be in (0, 90)");
  if (depth_jump_per_m < 0 || plane_patch_per_m < 0 || min_texture_contrast < 0 || image_margin_px < 0)
    throw Error("edge analysis: per-metre terms, contrast and margin must not be negative");
}

SceneEdgeStats analyzeEdges(const GeneratedScene& scene, const EdgeAnalysisOptions& options) {
  options.check();
  const auto t0 = std::chrono::steady_clock::now();
  SceneEdgeStats st = Analyzer(scene, options).run();
  st.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return st;
}

}  // namespace mfcalib::sim
