#pragma once
// An analytic calibration scene for the calibrator's tests: 3D line segments in the LiDAR frame, a
// binary edge image rendered by projecting them with a known T_camera_lidar and camera model, and LiDAR
// edge points sampled along them with noise (depth-discontinuous ones pushed outward by a known inflation).
#include <Eigen/Geometry>
#include <cmath>
#include <random>
#include <vector>

#include "mfcalib/calib/registration/beam_correction.hpp"
#include "mfcalib/calib/calibrator.hpp"
#include "mfcalib/calib/common/edge_types.hpp"
#include "mfcalib/calib/image_edges/image_edges.hpp"
#include "mfcalib/core/camera_model.hpp"
#include "mfcalib/core/se3.hpp"

namespace mfcalib::calib::synth {

struct Segment {
  Eigen::Vector3d a, b;  ///< LiDAR frame, metres
  EdgeType type = EdgeType::kDepthContinuous;
  int outward_sign = 1;  ///< depth-discontinuous: which side of the line the background is on
};

inline CameraModel testCamera() {
  CameraModel c;
  c.width = 1280;
  c.height = 1024;
  c.fx = 1000;
  c.fy = 1000;
  c.cx = 640;
  c.cy = 512;
  c.model = DistortionModel::kPlumbBob;
  c.distortion = {-0.08, 0.03, 0.0005, -0.0003, 0.0};
  c.check();
  return c;
}

/// LiDAR x forward, y left, z up -> camera x right, y down, z forward, plus a small offset.
inline Isometry3d testExtrinsic() {
  Eigen::Matrix3d R;
  R << 0, -1, 0, 0, 0, -1, 1, 0, 0;
  return makeIsometry(so3Exp(Eigen::Vector3d(0.01, -0.02, 0.015)) * R, Eigen::Vector3d(0.05, -0.08, 0.03));
}

/// Boxes at several ranges: edges in many directions (well-constrained).
inline std::vector<Segment> boxScene() {
  std::vector<Segment> s;
  auto box = [&](Eigen::Vector3d c, Eigen::Vector3d h) {  // centre, half sizes; front face edges + depth edges
    const double x0 = c.x() - h.x(), x1 = c.x() + h.x();
    const Eigen::Vector3d p00(x0, c.y() - h.y(), c.z() - h.z()), p01(x0, c.y() - h.y(), c.z() + h.z());
    const Eigen::Vector3d p10(x0, c.y() + h.y(), c.z() - h.z()), p11(x0, c.y() + h.y(), c.z() + h.z());
    // Front face outline: silhouette (depth-discontinuous) on top and sides, background behind.
    s.push_back({p01, p11, EdgeType::kDepthDiscontinuous, 1});
    s.push_back({p00, p01, EdgeType::kDepthDiscontinuous, 1});
    s.push_back({p10, p11, EdgeType::kDepthDiscontinuous, -1});
    // Receding edges (depth-continuous: two planes meet).
    s.push_back({p01, Eigen::Vector3d(x1, p01.y(), p01.z()), EdgeType::kDepthContinuous, 1});
    s.push_back({p11, Eigen::Vector3d(x1, p11.y(), p11.z()), EdgeType::kDepthContinuous, 1});
    // A painted diagonal stripe on the face (intensity).
    s.push_back({Eigen::Vector3d(x0, c.y() - 0.6 * h.y(), c.z() - 0.6 * h.z()),
                 Eigen::Vector3d(x0, c.y() + 0.6 * h.y(), c.z() + 0.5 * h.z()), EdgeType::kIntensity, 1});
  };
  box({6.0, 1.5, -0.5}, {0.5, 0.6, 0.7});
  box({8.0, -1.8, 0.2}, {0.6, 0.8, 0.9});
  box({5.0, -0.3, -1.0}, {0.4, 0.5, 0.4});
  box({10.0, 0.5, 1.3}, {0.5, 1.0, 0.5});
  box({4.0, 1.2, 1.0}, {0.3, 0.4, 0.3});
  return s;
}

/// Exact point-to-line residuals (sigma 0.5 px) of 41 points along each segment seen through
/// (camera, T): q on the projected line, `along_px` from the point's own projection along it, n the
/// line's normal; `segment` gets each residual's segment index.
inline std::vector<LineResidual> exactResiduals(const std::vector<Segment>& segs, const CameraModel& cam,
                                                const Isometry3d& T, std::vector<std::size_t>* segment = nullptr,
                                                double along_px = 0.0) {
  std::vector<LineResidual> out;
  for (std::size_t s = 0; s < segs.size(); ++s)
    for (int i = 0; i <= 40; ++i) {
      const Eigen::Vector3d P = segs[s].a + (segs[s].b - segs[s].a) * (i / 40.0);
      const Eigen::Vector3d P2 = P + (segs[s].b - segs[s].a).normalized() * 1e-3;
      if (!cam.inValidRegion(T * P, 5.0)) continue;
      const Eigen::Vector2d u = cam.project(T * P), d = (cam.project(T * P2) - u).normalized();
      LineResidual r;
      r.P = P;
      r.q = u + along_px * d;
      r.n = Eigen::Vector2d(-d.y(), d.x());
      r.sigma_px = 0.5;
      out.push_back(r);
      if (segment) segment->push_back(s);
    }
  return out;
}

/// Horizontal segments only, all along the LiDAR y axis: translation along y is unconstrained.
inline std::vector<Segment> parallelScene() {
  std::vector<Segment> s;
  for (int i = 0; i < 8; ++i) {
    const double x = 5.0 + 0.7 * i, z = -1.2 + 0.35 * i;
    s.push_back({Eigen::Vector3d(x, -30.0, z), Eigen::Vector3d(x, 30.0, z), EdgeType::kDepthContinuous, 1});
  }
  return s;
}

/// Avia-like beam: 0.28 x 0.03 degrees FWHM.
inline BeamModel aviaBeam() {
  BeamModel b;
  b.divergence_vertical_deg = 0.28;
  b.divergence_horizontal_deg = 0.03;
  b.divergence_is_fwhm = true;
  return b;
}

/// Binary edge image of the segments seen through (camera, T).
inline ImageEdges renderEdges(const std::vector<Segment>& segs, const CameraModel& cam, const Isometry3d& T) {
  std::vector<std::uint8_t> mask(static_cast<std::size_t>(cam.width) * cam.height, 0);
  for (const auto& s : segs) {
    const int n = 20000;
    for (int i = 0; i <= n; ++i) {
      const Eigen::Vector3d P = T * (s.a + (s.b - s.a) * (double(i) / n));
      if (!cam.inValidRegion(P)) continue;
      const Eigen::Vector2d uv = cam.project(P);
      const long x = std::lround(uv.x()), y = std::lround(uv.y());
      if (x >= 0 && y >= 0 && x < cam.width && y < cam.height) mask[static_cast<std::size_t>(y) * cam.width + x] = 255;
    }
  }
  return imageEdgesFromMask(cam.width, cam.height, mask);
}

/// LiDAR edge points every `step` metres with `noise` metres of Gaussian noise; depth-discontinuous
/// points are pushed outward by the threshold model's inflation for `beam` (when `inflate`).
inline LidarEdges sampleEdges(const std::vector<Segment>& segs, double step, double noise, std::uint64_t seed,
                              const BeamModel& beam, bool inflate, const BeamCorrectionOptions& bopts = {}) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> g(0.0, noise);
  LidarEdges e;
  for (const auto& s : segs) {
    const Eigen::Vector3d d = (s.b - s.a).normalized();
    const int n = static_cast<int>((s.b - s.a).norm() / step);
    for (int i = 0; i <= n; ++i) {
      LidarEdgePoint p;
      const Eigen::Vector3d P = s.a + (s.b - s.a) * (double(i) / std::max(n, 1));
      p.type = s.type;
      p.direction = d;
      p.range = P.norm();
      if (s.type == EdgeType::kDepthDiscontinuous) {
        Eigen::Vector3d u = P.normalized().cross(d).normalized() * s.outward_sign;
        // Background side: away from the box centre is what a silhouette has; the caller picks the sign.
        p.outward = u;
        p.point = P + (inflate ? predictedInflation(p.range, u, P.normalized(), beam, bopts) : 0.0) * u;
      } else {
        p.point = P;
      }
      p.point += Eigen::Vector3d(g(rng), g(rng), g(rng));
      e.points.push_back(p);
    }
  }
  return e;
}

inline CalibrationView makeView(const std::vector<Segment>& segs, std::uint64_t seed, bool inflate = true) {
  CalibrationView v;
  v.name = "synthetic";
  v.camera = testCamera();
  v.image_edges = renderEdges(segs, v.camera, testExtrinsic());
  v.beam = aviaBeam();
  v.lidar_edges = sampleEdges(segs, 0.01, 0.002, seed, v.beam, inflate);
  return v;
}

}  // namespace mfcalib::calib::synth
