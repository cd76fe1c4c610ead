// How biased is each edge type at the TRUE extrinsic? For a simulated capture with ground truth,
// matches every LiDAR edge point against the image edges at T_camera_lidar = ground truth and reports,
// per edge type, the signed point-to-line distance (Eq. 9's z_i without weights):
//  - depth-discontinuous points: signed along the projected outward direction (positive = the point
//    projects beyond the image silhouette, onto the background): the inflation bias in pixels, with
//    and without the beam correction;
//  - all types: the mean image-plane shift sum(z_i n_i)/N (px), which a registration absorbs as a
//    pose error, and the RMS distance.
// A calibrator started at the truth drifts by about these shifts; a type with a large mean shift is
// the one that biases the result. With the correction on it also prints the pull: one unweighted
// Gauss-Newton step from the truth with the residuals there, -H^-1 sum g_i z_i, of all matches and
// of each type's alone (the pose error those residuals would cause, camera axes).
//   bench_edge_bias CAPTURE_DIR [max_distance_px=4]
// Environment: EDGE_BIAS_CSV=FILE writes every match at the truth; IMAGE_EDGES_CSV=FILE every image edge;
// EDGE_BIAS_MIN_CONTRAST=C leaves out the matches whose image shows less than C grey levels across
// the LiDAR edge's projection (whether a floor on the image contrast would remove a pull);
// EDGE_BIAS_PULL=off prints the pull of the uncorrected matches instead (a thin-beam capture).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <iostream>

#include "mfcalib/calib/registration/beam_correction.hpp"
#include "mfcalib/calib/registration/solver.hpp"
#include "mfcalib/calib/pipeline.hpp"
#include "mfcalib/core/atomic_file.hpp"
#include "mfcalib/core/capture.hpp"
#include "mfcalib/core/error.hpp"
#include "mfcalib/core/image_io.hpp"

int main(int argc, char** argv) {
  using namespace mfcalib;
  using namespace mfcalib::calib;
  if (argc < 2) {
    std::cerr << "usage: bench_edge_bias CAPTURE_DIR [max_distance_px=4]\n";
    return 2;
  }
  try {
    const double max_d = argc > 2 ? std::atof(argv[2]) : 4.0;
    const Capture cap = loadCapture(readCaptureManifest(argv[1]));
    if (!cap.ground_truth) throw Error(argv[1], "the capture has no ground truth");
    const Image8 image = readImage8(cap.manifest.resolve(cap.manifest.image));
    PipelineOptions po;
    std::vector<std::string> warnings;
    std::vector<StageTiming> timings;
    const CalibrationView v = prepareView(cap, image, po, &warnings, &timings);
    const Isometry3d T = cap.ground_truth->T_camera_lidar;
    if (const char* dump = std::getenv("IMAGE_EDGES_CSV")) {
      // Every image edge position (sub-pixel) with its unit gradient, for plotting against the scene.
      std::string csv = "u,v,gx,gy\n";
      char line[96];
      const ImageEdges& e = v.image_edges;
      for (std::size_t i = 0; i < e.pixels.size(); ++i) {
        const Eigen::Vector2f g = i < e.normals.size() ? e.normals[i] : Eigen::Vector2f::Zero();
        std::snprintf(line, sizeof line, "%.3f,%.3f,%.4f,%.4f\n", e.pixels[i].x(), e.pixels[i].y(), g.x(), g.y());
        csv += line;
      }
      writeTextAtomic(dump, csv);
    }
    // Grey level (mean of the colour channels) at the nearest pixel.
    auto grey = [&](Eigen::Vector2d p) {
      const int x = std::clamp(static_cast<int>(std::lround(p.x())), 0, image.width - 1);
      const int y = std::clamp(static_cast<int>(std::lround(p.y())), 0, image.height - 1);
      double g = 0.0;
      for (int c = 0; c < std::min(3, image.channels); ++c) g += image.at(x, y, c);
      return g / std::min(3, image.channels);
    };
    // The image's contrast across a line through uv with normal n: 3 px to either side.
    auto contrastAt = [&](const Eigen::Vector2d& uv, const Eigen::Vector2d& n) {
      return std::abs(grey(uv + 3.0 * n) - grey(uv - 3.0 * n));
    };
    // EDGE_BIAS_PULL=off: the pull of the uncorrected matches (a thin-beam capture, whose edges are
    // not inflated, calibrates with the correction off).
    const char* pull_env = std::getenv("EDGE_BIAS_PULL");
    const int pull_section = pull_env != nullptr && std::string(pull_env) == "off" ? 0 : 1;
    const char* min_contrast_env = std::getenv("EDGE_BIAS_MIN_CONTRAST");
    const double min_contrast = min_contrast_env ? std::atof(min_contrast_env) : 0.0;
    for (int corrected = 0; corrected < 2; ++corrected) {
      BeamCorrectionOptions bo = po.calibrator.beam;
      bo.enabled = corrected == 1;
      std::vector<MatchPoint> pts;
      std::vector<Eigen::Vector3d> outward;
      for (std::size_t i = 0; i < v.lidar_edges.points.size(); ++i) {
        const LidarEdgePoint& p = v.lidar_edges.points[i];
        MatchPoint m;
        m.P = p.point - inflationBias(p, v.beam, bo);
        m.direction = p.direction;
        m.type = p.type;
        m.source = static_cast<int>(i);
        pts.push_back(m);
        outward.push_back(p.outward);
      }
      MatchResult mr = matchEdges(pts, v.camera, v.image_edges, T, max_d, po.calibrator.matcher);
      if (min_contrast > 0.0) {
        mr.matches.erase(std::remove_if(mr.matches.begin(), mr.matches.end(), [&](const EdgeMatch& m) {
          return contrastAt(v.camera.project(T * pts[static_cast<std::size_t>(m.point)].P), m.n) < min_contrast;
        }), mr.matches.end());
      }
      if (const char* dump = std::getenv("EDGE_BIAS_CSV"); dump && corrected == 0) {
        // Every match at the truth, for plotting: type, projected u v, line normal, signed distance, range.
        // bias_mm: the beam model's E_i (toward the image line's side it falls on, signed along the
        // projected outward direction; 0 for other types), what the correction would move the point by.
        // contrast: the image's contrast across the point's own projection (does the image show an
        // edge where the LiDAR edge is?); line_contrast: across the matched image line.
        std::string csv = "type,u,v,nx,ny,d,range,outward_px,bias_px,fg_intensity,bg_intensity,bg_range,contrast,line_contrast\n";
        BeamCorrectionOptions on = po.calibrator.beam;
        on.enabled = true;
        char line[256];
        for (const EdgeMatch& m : mr.matches) {
          const MatchPoint& mp = pts[static_cast<std::size_t>(m.point)];
          const Eigen::Vector2d uv = v.camera.project(T * mp.P);
          const LidarEdgePoint& lp = v.lidar_edges.points[static_cast<std::size_t>(mp.source)];
          double out_px = 0.0, bias_px = 0.0;
          if (lp.outward.squaredNorm() > 0.5) {
            const Eigen::Vector2d o = v.camera.project(T * (mp.P + 0.01 * lp.outward)) - uv;
            out_px = (o.dot(m.n) >= 0.0 ? 1.0 : -1.0) * m.distance_px;  // + = beyond the silhouette
            const Eigen::Vector2d b = v.camera.project(T * (mp.P - inflationBias(lp, v.beam, on))) - uv;
            bias_px = b.dot(o.normalized());  // where the correction moves it, along outward (px)
          }
          const double contrast = contrastAt(uv, m.n);
          const double line_contrast = contrastAt(uv - m.distance_px * m.n, m.n);  // the foot on the line
          std::snprintf(line, sizeof line, "%d,%.2f,%.2f,%.4f,%.4f,%.4f,%.3f,%.3f,%.3f,%.1f,%.1f,%.3f,%.1f,%.1f\n", static_cast<int>(m.type),
                        uv.x(), uv.y(), m.n.x(), m.n.y(), m.distance_px, mp.P.norm(), out_px, bias_px, lp.fg_intensity,
                        lp.bg_intensity, lp.bg_range, contrast, line_contrast);
          csv += line;
        }
        writeTextAtomic(dump, csv);
      }
      std::printf("beam correction %s, matches within %.1f px at the ground truth:\n", corrected ? "ON" : "off", max_d);
      for (int t = 0; t < kNumEdgeTypes; ++t) {
        Eigen::Vector2d shift = Eigen::Vector2d::Zero();
        double sq = 0.0, out_sum = 0.0;
        std::size_t n = 0, n_out = 0, beyond = 0;
        for (const EdgeMatch& m : mr.matches) {
          if (static_cast<int>(m.type) != t) continue;
          ++n;
          shift += m.distance_px * m.n;
          sq += m.distance_px * m.distance_px;
          const MatchPoint& mp = pts[static_cast<std::size_t>(m.point)];
          const Eigen::Vector3d& o = outward[static_cast<std::size_t>(mp.source)];
          if (o.squaredNorm() > 0.5) {
            // Image direction of the outward vector: project a point 1 cm further out.
            const Eigen::Vector3d Pc = T * mp.P, Po = T * (mp.P + 0.01 * o);
            const Eigen::Vector2d a = v.camera.project(Pc), b = v.camera.project(Po);
            const double s = (b - a).dot(m.n) >= 0.0 ? 1.0 : -1.0;
            out_sum += s * m.distance_px;
            ++n_out;
            if (s * m.distance_px > 0.0) ++beyond;
          }
        }
        if (n == 0) continue;
        std::printf("  %-20s %6zu matches  rms %.2f px  mean shift (%+.3f, %+.3f) px", edgeTypeName(EdgeType(t)).c_str(), n,
                    std::sqrt(sq / n), shift.x() / n, shift.y() / n);
        if (n_out > 0) std::printf("  outward %+.3f px (%.0f%% beyond)", out_sum / n_out, 100.0 * beyond / n_out);
        std::printf("\n");
      }
      if (corrected == pull_section) {
        std::vector<LineResidual> res;
        std::vector<EdgeType> types;
        for (const EdgeMatch& m : mr.matches) {
          LineResidual r;
          r.P = pts[static_cast<std::size_t>(m.point)].P;
          r.q = m.q;
          r.n = m.n;
          res.push_back(r);
          types.push_back(m.type);
        }
        SolverOptions so;
        so.loss = RobustLoss::kNone;
        const std::vector<TangentRow> rows = tangentRows(res, {v.camera}, T, so);
        if (rows.empty()) {
          std::printf("pull at the ground truth: no matches, no pull\n");
          continue;
        }
        const std::vector<double> z = lineResiduals(res, {v.camera}, T);
        const Matrix6d Hi = inverseTangentHessian(hessianOfRows(rows), 0.0);
        std::printf("pull at the ground truth%s (one Gauss-Newton step, rotation deg / translation cm, camera x y z):\n",
                    corrected ? "" : ", beam correction off");
        for (int t = -1; t < kNumEdgeTypes; ++t) {
          Vector6d g = Vector6d::Zero();
          for (std::size_t i = 0; i < rows.size(); ++i)
            if (rows[i].valid && std::isfinite(z[i]) && (t < 0 || static_cast<int>(types[i]) == t)) g += rows[i].g * z[i];
          const Vector6d x = -Hi * g;
          std::printf("  %-20s rotation %+.3f %+.3f %+.3f  translation %+.2f %+.2f %+.2f\n",
                      t < 0 ? "all" : edgeTypeName(EdgeType(t)).c_str(), x[0] * 180.0 / M_PI, x[1] * 180.0 / M_PI,
                      x[2] * 180.0 / M_PI, x[3] * 100.0, x[4] * 100.0, x[5] * 100.0);
        }
      }
    }
    return 0;
  } catch (const std::exception& e) {
    std::cerr << "bench_edge_bias: " << e.what() << "\n";
    return 1;
  }
}
