#pragma once
// The order in which a refined pulse traces its edge sub-rays, so that it can stop once its echo is
// settled (lidar_sim.hpp, edge refinement).
//
// The edge sampler's sub-rays (beam.hpp: the core's and the rim's equal-probability strata along a
// Fibonacci spiral) are put in a progressive order: within the core and within the rim, a greedy
// farthest-point order in the footprint (sigma units), so that every prefix is spread over the
// footprint as evenly as a set of its size can be; the two are interleaved in proportion, so every
// prefix holds its share of rim sub-rays. A prefix is an estimate of the full set: each of its
// sub-rays takes the energy of the full set's sub-rays nearest to it (their Voronoi cell in the
// footprint, within its family), so the prefix's weights sum to the full set's, core and rim each,
// and the full prefix is the sampler's own weights exactly.
//
// Checkpoints (prefix sizes at which the echo is formed): kEdgeBatch, then doubling, then the whole
// set. Fixed for a run, built once: nothing of it is computed per pulse.
#include <vector>

#include "mfcalib/sim/beam.hpp"

namespace mfcalib::sim::detail {

constexpr int kEdgeBatch = 32;  // the first checkpoint: two 16-wide packets

class EdgeSchedule {
 public:
  EdgeSchedule() = default;
  explicit EdgeSchedule(const BeamSampler& sampler);

  int size() const { return static_cast<int>(order_.size()); }
  /// Sampler index of the sub-ray traced in slot s.
  const int* order() const { return order_.data(); }
  /// Slot of sampler index k.
  int slotOf(int k) const { return slot_[static_cast<std::size_t>(k)]; }
  int checkpoints() const { return static_cast<int>(sizes_.size()); }
  /// Prefix size at checkpoint i (increasing; the last is size()).
  int checkpointSize(int i) const { return sizes_[static_cast<std::size_t>(i)]; }
  /// Weights of slots [0, checkpointSize(i)) at checkpoint i (Voronoi cells' energies).
  const double* weights(int i) const { return weights_[static_cast<std::size_t>(i)].data(); }

 private:
  std::vector<int> order_, slot_, sizes_;
  std::vector<std::vector<double>> weights_;
};

}  // namespace mfcalib::sim::detail
