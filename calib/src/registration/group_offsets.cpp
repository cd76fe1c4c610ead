// Shared offsets of neighbouring matches (group_offsets.hpp).
#include "mfcalib/calib/registration/group_offsets.hpp"

#include <cmath>

#include "mfcalib/core/error.hpp"

namespace mfcalib::calib {

void GroupOffsetOptions::check() const {
  if (!(cell_px >= 0.0 && std::isfinite(cell_px))) throw Error("fine.group_offsets: cell_px must be >= 0");
  if (!(scale_px > 0.0 && std::isfinite(scale_px))) throw Error("fine.group_offsets: scale_px must be > 0");
  if (min_members < 2) throw Error("fine.group_offsets: min_members must be >= 2");
}

std::int64_t groupKey(int camera, EdgeType type, const Eigen::Vector2d& q, const Eigen::Vector2d& n, double cell_px,
                      double* sign) {
  // Canonical normal: x > 0, or x == 0 and y > 0; its angle then lies in (-90, 90] deg.
  const bool flip = n.x() < 0.0 || (n.x() == 0.0 && n.y() < 0.0);
  *sign = flip ? -1.0 : 1.0;
  const Eigen::Vector2d c = flip ? Eigen::Vector2d(-n) : n;
  const double angle = std::atan2(c.y(), c.x());  // (-pi/2, pi/2]
  const auto bin = static_cast<std::int64_t>(std::min(3.0, std::floor((angle + M_PI / 2.0) / (M_PI / 4.0))));
  const auto cx = static_cast<std::int64_t>(std::floor(q.x() / cell_px));
  const auto cy = static_cast<std::int64_t>(std::floor(q.y() / cell_px));
  // Cells are at most ~10^4 per axis for any image; the fields do not overlap.
  return ((((static_cast<std::int64_t>(camera) * 4 + static_cast<std::int64_t>(type)) * 4 + bin) * 65536 + (cy + 32768)) *
          65536) +
         (cx + 32768);
}

GroupWeights groupOffsetWeights(const std::vector<double>& z, const std::vector<std::int64_t>& keys,
                                const std::vector<double>& signs, const GroupOffsetOptions& o) {
  if (z.size() != keys.size() || z.size() != signs.size())
    throw Error("fine.group_offsets: residuals, keys and signs differ in length");
  struct Sum {
    double z = 0.0;
    std::size_t n = 0;
  };
  std::unordered_map<std::int64_t, Sum> sums;
  for (std::size_t i = 0; i < z.size(); ++i) {
    if (!std::isfinite(z[i])) continue;
    Sum& s = sums[keys[i]];
    s.z += signs[i] * z[i];
    ++s.n;
  }
  GroupWeights out;
  for (const auto& [key, s] : sums) {
    if (s.n < o.min_members) continue;
    const double m = s.z / static_cast<double>(s.n) / o.scale_px;
    out[key] = 1.0 / (1.0 + m * m);
  }
  return out;
}

}  // namespace mfcalib::calib
