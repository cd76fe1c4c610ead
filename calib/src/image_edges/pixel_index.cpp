// Exact k-nearest-neighbour queries over edge pixels with a uniform grid (see image_edges.hpp).
#include <algorithm>
#include <cmath>
#include <limits>

#include "mfcalib/calib/image_edges/image_edges.hpp"

namespace mfcalib::calib {

void PixelIndex::build(const std::vector<Eigen::Vector2d>& points, int width, int height, int cell_px) {
  points_ = points;
  cell_ = std::max(1, cell_px);
  cols_ = std::max(1, (width + cell_ - 1) / cell_);
  rows_ = std::max(1, (height + cell_ - 1) / cell_);
  const std::size_t ncells = static_cast<std::size_t>(cols_) * rows_;
  cell_start_.assign(ncells + 1, 0);
  std::vector<int> cell_of(points_.size());
  for (std::size_t i = 0; i < points_.size(); ++i) {
    const int cx = std::clamp(static_cast<int>(std::floor(points_[i].x() / cell_)), 0, cols_ - 1);
    const int cy = std::clamp(static_cast<int>(std::floor(points_[i].y() / cell_)), 0, rows_ - 1);
    cell_of[i] = cy * cols_ + cx;
    ++cell_start_[static_cast<std::size_t>(cell_of[i]) + 1];
  }
  for (std::size_t c = 0; c < ncells; ++c) cell_start_[c + 1] += cell_start_[c];
  order_.resize(points_.size());
  std::vector<int> fill(cell_start_.begin(), cell_start_.end() - 1);
  for (std::size_t i = 0; i < points_.size(); ++i) order_[static_cast<std::size_t>(fill[cell_of[i]]++)] = static_cast<int>(i);
}

int PixelIndex::knn(const Eigen::Vector2d& q, int k, double max_radius, int* indices, double* sq_dists) const {
  if (points_.empty() || k <= 0) return 0;
  const double r2max = max_radius * max_radius;
  int found = 0;
  // Insert into the sorted (nearest first) arrays, keeping at most k.
  auto consider = [&](int idx) {
    const double d2 = (points_[static_cast<std::size_t>(idx)] - q).squaredNorm();
    if (d2 > r2max) return;
    if (found == k && d2 >= sq_dists[k - 1]) return;
    int pos = found < k ? found++ : k - 1;
    while (pos > 0 && sq_dists[pos - 1] > d2) {
      sq_dists[pos] = sq_dists[pos - 1];
      indices[pos] = indices[pos - 1];
      --pos;
    }
    sq_dists[pos] = d2;
    indices[pos] = idx;
  };
  const int qx = static_cast<int>(std::floor(q.x() / cell_));
  const int qy = static_cast<int>(std::floor(q.y() / cell_));
  const int max_ring = static_cast<int>(std::ceil(max_radius / cell_)) + 1;
  for (int ring = 0; ring <= max_ring; ++ring) {
    // Every point in a ring >= r is at least (r - 1) * cell away from q (q lies inside its cell).
    const double ring_min = (ring - 1) * static_cast<double>(cell_);
    if (ring > 0 && ring_min > max_radius) break;
    if (found == k && ring > 0 && ring_min * ring_min >= sq_dists[k - 1]) break;
    for (int dy = -ring; dy <= ring; ++dy) {
      const int cy = qy + dy;
      if (cy < 0 || cy >= rows_) continue;
      const bool edge_row = (dy == -ring || dy == ring);
      for (int dx = -ring; dx <= ring; dx += (edge_row ? 1 : 2 * std::max(ring, 1))) {
        const int cx = qx + dx;
        if (cx >= 0 && cx < cols_) {
          const std::size_t c = static_cast<std::size_t>(cy) * cols_ + cx;
          for (int j = cell_start_[c]; j < cell_start_[c + 1]; ++j) consider(order_[static_cast<std::size_t>(j)]);
        }
        if (ring == 0) break;
      }
    }
  }
  return found;
}

}  // namespace mfcalib::calib
