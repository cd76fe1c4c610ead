// Covariance of the pose from systematic edge shifts (edge_bias.hpp).
#include "mfcalib/calib/search/edge_bias.hpp"

#include <cmath>
#include <map>
#include <tuple>

#include "mfcalib/core/error.hpp"

namespace mfcalib::calib {

void EdgeBiasOptions::check() const {
  if (!(type_shift_px >= 0.0) || !(region_shift_px >= 0.0)) throw Error("verdict.edge_bias: shifts must be >= 0 px");
  if (!(region_cell_px > 0.0)) throw Error("verdict.edge_bias: region_cell_px must be > 0");
}

namespace {

using Matrix62 = Eigen::Matrix<double, 6, 2>;

}  // namespace

Matrix6d edgeBiasCovariance(const std::vector<LineResidual>& residuals, const std::vector<TangentRow>& rows,
                            const std::vector<EdgeType>& types, const EdgeBiasOptions& o) {
  if (rows.size() != residuals.size() || types.size() != residuals.size())
    throw Error("verdict.edge_bias: residuals, rows and types differ in length");
  if (o.type_shift_px == 0.0 && o.region_shift_px == 0.0) return Matrix6d::Zero();
  // Ordered maps: the sums run in one order whatever produced the residuals.
  std::map<std::tuple<int, int>, Matrix62> by_type;
  std::map<std::tuple<int, int, long, long>, Matrix62> by_region;
  for (std::size_t i = 0; i < residuals.size(); ++i) {
    const TangentRow& row = rows[i];
    if (!row.valid) continue;
    const LineResidual& r = residuals[i];
    // d(xi) = H^-1 sum w_i g_i (n_i . s) / sigma_i for a shift s of the edges under residual i.
    const Matrix62 a = row.weight * row.g * r.n.transpose() / r.sigma_px;
    const int t = static_cast<int>(types[i]);
    auto [it, fresh] = by_type.try_emplace({r.camera, t}, Matrix62::Zero());
    it->second += a;
    const long cx = static_cast<long>(std::floor(r.q.x() / o.region_cell_px));
    const long cy = static_cast<long>(std::floor(r.q.y() / o.region_cell_px));
    auto [jt, fresh2] = by_region.try_emplace({r.camera, t, cy, cx}, Matrix62::Zero());
    jt->second += a;
  }
  Matrix6d M = Matrix6d::Zero();
  const double bt2 = o.type_shift_px * o.type_shift_px, br2 = o.region_shift_px * o.region_shift_px;
  for (const auto& [key, a] : by_type) M += bt2 * a * a.transpose();
  for (const auto& [key, a] : by_region) M += br2 * a * a.transpose();
  // Null directions left out: a direction the data do not hold is already refused as
  // unconstrained, and 1/0 there would leak rounding into the others.
  const Matrix6d Hi = inverseTangentHessian(hessianOfRows(rows), 0.0);
  return Hi * M * Hi.transpose();
}

}  // namespace mfcalib::calib
