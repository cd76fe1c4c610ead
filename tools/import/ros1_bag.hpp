#pragma once
// The ROS 1 reader behind openBag() (bag.hpp).
#include "import/bag.hpp"

namespace mfcalib::bag {
std::unique_ptr<Bag> openRos1Bag(const std::filesystem::path& path);
}  // namespace mfcalib::bag
