#pragma once
// The ROS 2 reader behind openBag() (bag.hpp): sqlite3 storage, one or more .db3 files.
#include "import/bag.hpp"

namespace mfcalib::bag {
/// `path`: a .db3 file, or a bag folder (metadata.yaml, else its *.db3 files in name order).
std::unique_ptr<Bag> openRos2Bag(const std::filesystem::path& path);
}  // namespace mfcalib::bag
