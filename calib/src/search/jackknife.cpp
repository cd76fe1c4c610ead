// Spatial jackknife of the final estimate (jackknife.hpp).
#include "mfcalib/calib/search/jackknife.hpp"

#include <cmath>

#include "mfcalib/core/error.hpp"

namespace mfcalib::calib {
namespace {

/// Residuals a re-solve keeps at least, and the run at least per group: a 6-parameter pose from
/// fewer is dominated by which few matches remain, not by the region left out.
constexpr std::size_t kMinResidualsPerSolve = 20;

}  // namespace

void JackknifeOptions::check() const {
  if (groups < 0 || groups > 32 || !(cell_px > 0.0)) throw Error("jackknife: groups must be in [0, 32] and cell_px > 0");
}

JackknifeResult regionJackknife(const std::vector<LineResidual>& residuals, const std::vector<CameraModel>& cameras,
                                const Isometry3d& T_final, const SolverOptions& solver, const JackknifeOptions& o) {
  JackknifeResult out;
  const int G = o.groups;
  if (G < 2 || residuals.size() < kMinResidualsPerSolve * static_cast<std::size_t>(G) || !(o.cell_px > 0.0)) return out;
  // Cells are dealt to groups along a diagonal pattern ((cx + 2 cy) mod G), so every group samples
  // the whole image rather than one quadrant, and neighbouring cells fall into different groups.
  std::vector<int> group(residuals.size());
  std::vector<std::size_t> count(static_cast<std::size_t>(G), 0);
  for (std::size_t i = 0; i < residuals.size(); ++i) {
    const long cx = static_cast<long>(std::floor(residuals[i].q.x() / o.cell_px));
    const long cy = static_cast<long>(std::floor(residuals[i].q.y() / o.cell_px));
    const long g = ((cx + 2 * cy + 7 * residuals[i].camera) % G + G) % G;
    group[i] = static_cast<int>(g);
    ++count[static_cast<std::size_t>(g)];
  }
  std::vector<Vector6d> x;
  std::vector<LineResidual> subset;
  for (int g = 0; g < G; ++g) {
    // A group that is empty leaves nothing out; one that holds (nearly) every match leaves too few
    // to solve with (a mid40's matches all in one cell's diagonal threw "no residuals" here).
    if (count[static_cast<std::size_t>(g)] == 0 || residuals.size() - count[static_cast<std::size_t>(g)] < kMinResidualsPerSolve) continue;
    subset.clear();
    for (std::size_t i = 0; i < residuals.size(); ++i)
      if (group[i] != g) subset.push_back(residuals[i]);
    const SolverResult s = solvePose(subset, cameras, T_final, solver);
    ++out.solves;
    if (!s.usable) continue;
    x.push_back(boxminus(s.T_camera_lidar, T_final));
  }
  if (x.size() < 2) return out;
  Vector6d mean = Vector6d::Zero();
  for (const auto& v : x) mean += v;
  mean /= static_cast<double>(x.size());
  const double n = static_cast<double>(x.size());
  for (const auto& v : x) out.covariance += (v - mean) * (v - mean).transpose();
  out.covariance *= (n - 1.0) / n;
  out.computed = true;
  return out;
}

}  // namespace mfcalib::calib
