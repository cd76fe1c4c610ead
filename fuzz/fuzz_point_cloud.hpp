#pragma once
// One body for the three point cloud targets (PCD, PLY, KITTI .bin): read everything, then only
// the fields the calibrator loads (a different code path: columns are skipped), and touch the
// result so that a reader returning inconsistent sizes is caught here, not later.
#include <cmath>
#include <string>

#include "fuzz_common.hpp"
#include "mfcalib/core/point_cloud_io.hpp"

namespace mfcalib::fuzz {

inline void fuzzPointCloud(const std::string& name, const std::uint8_t* data, std::size_t size) {
  const fs::path file = writeInput(name, data, size);
  PointCloudReadOptions subset;
  subset.fields = std::vector<std::string>{"intensity", "ring"};
  for (const PointCloudReadOptions& options : {PointCloudReadOptions{}, subset}) {
    expectOnlyMfcalibErrors([&] {
      PointCloudReadReport report;
      const PointCloud cloud = readPointCloud(file, options, &report);
      cloud.checkConsistent();
      // The readers promise finite points only.
      for (const auto& p : cloud.points)
        if (!p.allFinite()) {
          std::fprintf(stderr, "fuzz: %s returned a non-finite point\n", name.c_str());
          std::abort();
        }
      if (report.dropped_non_finite + cloud.size() > report.points_in_file) {
        std::fprintf(stderr, "fuzz: %s: more points than the file holds\n", name.c_str());
        std::abort();
      }
    });
  }
}

}  // namespace mfcalib::fuzz
