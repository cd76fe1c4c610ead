#pragma once
// Local edge refinement: which of a refined pulse's edge sub-rays it traces (lidar_sim.hpp,
// LidarSimOptions::edge_refinement).
//
// The first pass's N sub-rays cut the footprint into N cells: every edge sub-ray belongs to the
// first-pass sub-ray nearest to it in the footprint's sigma units. Both samplers turn their spiral
// by the same angle for a pulse (beam.cpp, RandomStream purpose 1), so the cells are the same for
// every pulse and are built once per run. A refined pulse traces the edge sub-rays of the cells an
// edge may cross: those whose first-pass sub-ray disagrees with a neighbouring one (a hit against a
// miss, another object, or off its plane by more than the straddle range), with a probe beside it
// on the clip ellipse, or, for the innermost cells, with the central ray. Every other cell lies on
// one surface: its first-pass sub-ray stands for it, with the energy of the cell's edge sub-rays.
// So the pulse is sampled as finely as the full refinement where the edge is and as an unrefined
// pulse elsewhere, and it traces and forms its echo from a fraction of the edge sub-rays.
#include <Eigen/Core>
#include <utility>
#include <vector>

#include "mfcalib/sim/beam.hpp"

namespace mfcalib::sim::detail {

class EdgeCells {
 public:
  EdgeCells() = default;
  /// Cells of `first`'s sub-rays over `edge`'s (first.size() >= 2).
  EdgeCells(const BeamSampler& first, const BeamSampler& edge);

  int cells() const { return static_cast<int>(weight_.size()); }
  /// Edge sampler indices of cell i, ascending, and how many.
  const int* members(int i) const { return members_.data() + member_begin_[static_cast<std::size_t>(i)]; }
  int memberCount(int i) const {
    return member_begin_[static_cast<std::size_t>(i) + 1] - member_begin_[static_cast<std::size_t>(i)];
  }
  /// How far cell i's members lie from its first-pass sub-ray, footprint sigmas (the largest).
  double extent(int i) const { return extent_[static_cast<std::size_t>(i)]; }
  /// The energy of cell i: the sum of its members' weights (the cells' sum to 1).
  double weight(int i) const { return weight_[static_cast<std::size_t>(i)]; }
  /// The pairs of neighbouring first-pass sub-rays (i < j), each once.
  const std::vector<std::pair<int, int>>& pairs() const { return pairs_; }
  /// The cells compared with the central ray (the ones nearest the footprint's centre).
  const std::vector<int>& inner() const { return inner_; }
  /// The k (<= 4) cells nearest the unit offset p (spiral frame, sigma units), into out.
  void nearest(const Eigen::Vector2d& p, int k, int* out) const;

 private:
  std::vector<Eigen::Vector2d> sites_;  // the first pass's unit offsets
  std::vector<int> by_radius_;          // site indices, the outermost first (nearest()'s search order)
  std::vector<int> member_begin_, members_, inner_;
  std::vector<std::pair<int, int>> pairs_;
  std::vector<double> weight_, extent_;
};

}  // namespace mfcalib::sim::detail
