// The voxel grid of the depth-continuous edges (voxel_grid.hpp), built by a counting sort: each
// block of points counts its memberships per voxel, the counts give every (voxel, block) its place,
// and each block writes its points there. The only scratch beyond the members themselves is a
// table of the voxels each block touches: a point near a face, edge or corner of a voxel belongs to
// up to eight (on a scene whose walls lie on voxel faces, about three per point), and sorting
// (key, point) pairs instead held 16 bytes per membership besides the 4 of the result.
#include "lidar_edges/voxel_grid.hpp"

#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>

#include "mfcalib/calib/lidar_edges/voxel_planes.hpp"
#include "mfcalib/core/huge_pages.hpp"

namespace mfcalib::calib {

namespace {

// Fixed blocks (not threads), so that nothing depends on scheduling.
constexpr std::size_t kBlock = 1 << 16;

// Calls emit(key) for each voxel point p belongs to, in a fixed order.
template <class Emit>
void forEachVoxelOf(const Eigen::Vector3f& p, double v, double margin, Emit&& emit) {
  std::int64_t lo[3], hi[3];
  for (int a = 0; a < 3; ++a) {
    const double x = p[a];
    const auto c = static_cast<std::int64_t>(std::floor(x / v));
    const double f = x - static_cast<double>(c) * v;  // in [0, v)
    lo[a] = f < margin ? c - 1 : c;
    hi[a] = v - f <= margin ? c + 1 : c;
  }
  for (auto x = lo[0]; x <= hi[0]; ++x)
    for (auto y = lo[1]; y <= hi[1]; ++y)
      for (auto z = lo[2]; z <= hi[2]; ++z) emit(packVoxelKey(x, y, z));
}

// The voxels one block touches, numbered in the order first seen: open addressing with linear
// probing, reused from block to block (a block touches a few hundred to a few thousand voxels).
class BlockVoxels {
 public:
  void clear() {
    std::fill(slot_index_.begin(), slot_index_.end(), kEmpty);
    keys_.clear();
  }
  /// The number of `key`, given the next one when new.
  std::uint32_t insert(std::uint64_t key) {
    if (2 * (keys_.size() + 1) > slot_index_.size()) grow();
    std::size_t s = slot(key);
    while (slot_index_[s] != kEmpty) {
      if (slot_key_[s] == key) return slot_index_[s];
      s = (s + 1) & mask_;
    }
    slot_key_[s] = key;
    slot_index_[s] = static_cast<std::uint32_t>(keys_.size());
    keys_.push_back(key);
    return slot_index_[s];
  }
  const std::vector<std::uint64_t>& keys() const { return keys_; }

 private:
  static constexpr std::uint32_t kEmpty = 0xFFFFFFFFu;
  std::size_t slot(std::uint64_t key) const { return static_cast<std::size_t>(splitMix64(key)) & mask_; }
  void grow() {
    const std::size_t cap = std::max<std::size_t>(1024, 2 * slot_index_.size());
    slot_key_.assign(cap, 0);
    slot_index_.assign(cap, kEmpty);
    mask_ = cap - 1;
    for (std::uint32_t i = 0; i < keys_.size(); ++i) {
      std::size_t s = slot(keys_[i]);
      while (slot_index_[s] != kEmpty) s = (s + 1) & mask_;
      slot_key_[s] = keys_[i];
      slot_index_[s] = i;
    }
  }
  std::vector<std::uint64_t> slot_key_;
  std::vector<std::uint32_t> slot_index_;
  std::vector<std::uint64_t> keys_;
  std::size_t mask_ = 0;
};

// What one block touches: its voxels (first-seen order) and, per voxel, its number of members,
// then where in `members` its next one goes.
struct BlockCounts {
  std::vector<std::uint64_t> keys;
  std::vector<std::size_t> counts;
};

}  // namespace

VoxelGrid buildVoxelGrid(const std::vector<Eigen::Vector3f>& pts, double v, double margin) {
  const std::size_t np = pts.size(), nblocks = (np + kBlock - 1) / kBlock;
  auto blockEnd = [&](std::size_t b) { return std::min(np, (b + 1) * kBlock); };
  std::vector<BlockCounts> blocks(nblocks);
  tbb::enumerable_thread_specific<BlockVoxels> tables;
  tbb::parallel_for(std::size_t{0}, nblocks, [&](std::size_t b) {
    BlockVoxels& table = tables.local();
    table.clear();
    BlockCounts& bc = blocks[b];
    for (std::size_t k = b * kBlock; k < blockEnd(b); ++k)
      forEachVoxelOf(pts[k], v, margin, [&](std::uint64_t key) {
        const std::uint32_t i = table.insert(key);
        if (i == bc.counts.size()) bc.counts.push_back(0);
        ++bc.counts[i];
      });
    bc.keys = table.keys();
  });

  // Voxels in key order; within a voxel, the blocks in order, so its members stay ascending.
  struct Entry {
    std::uint64_t key;
    std::uint32_t block, index;
  };
  std::vector<Entry> entries;
  std::size_t n_entries = 0;
  for (const auto& bc : blocks) n_entries += bc.keys.size();
  entries.reserve(n_entries);
  for (std::size_t b = 0; b < nblocks; ++b)
    for (std::uint32_t i = 0; i < blocks[b].keys.size(); ++i)
      entries.push_back({blocks[b].keys[i], static_cast<std::uint32_t>(b), i});
  std::sort(entries.begin(), entries.end(), [](const Entry& a, const Entry& b) {
    return a.key != b.key ? a.key < b.key : a.block < b.block;
  });
  VoxelGrid g;
  std::size_t n_voxels = 0;
  for (std::size_t e = 0; e < entries.size(); ++e) n_voxels += (e == 0 || entries[e].key != entries[e - 1].key) ? 1 : 0;
  g.keys.reserve(n_voxels);
  g.begin.reserve(n_voxels + 1);
  std::size_t next = 0;
  for (std::size_t e = 0; e < entries.size(); ++e) {
    if (e == 0 || entries[e].key != entries[e - 1].key) {
      g.keys.push_back(entries[e].key);
      g.begin.push_back(next);
    }
    std::size_t& c = blocks[entries[e].block].counts[entries[e].index];
    const std::size_t n = c;
    c = next;  // from here on: where the block's next member of this voxel goes
    next += n;
  }
  g.begin.push_back(next);
  std::vector<Entry>().swap(entries);

  reserveHugePages(g.members, next);
  g.members.resize(next);
  tbb::parallel_for(std::size_t{0}, nblocks, [&](std::size_t b) {
    BlockVoxels& table = tables.local();
    table.clear();
    BlockCounts& bc = blocks[b];
    for (std::uint64_t key : bc.keys) table.insert(key);  // the same numbers as when counting
    for (std::size_t k = b * kBlock; k < blockEnd(b); ++k)
      forEachVoxelOf(pts[k], v, margin, [&](std::uint64_t key) {
        g.members[bc.counts[table.insert(key)]++] = static_cast<std::uint32_t>(k);
      });
  });
  return g;
}

}  // namespace mfcalib::calib
