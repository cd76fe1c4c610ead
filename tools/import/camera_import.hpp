#pragma once
// The camera side of an import: which frame (or the mean of which frames), its file, and the
// intrinsics from a CameraInfo.
#include <cstdint>
#include <filesystem>
#include <string>

#include "import/bag.hpp"
#include "import/bag_import.hpp"
#include "import/messages.hpp"
#include "mfcalib/core/camera_model.hpp"

namespace mfcalib::bag {

struct ChosenImage {
  ImageMessage image;         ///< the frame, or the mean frame (raw pixels)
  std::int64_t time_ns = 0;   ///< receive time of the (first) frame
  int averaged = 1;
  double max_shift_px = 0.0;  ///< mean: the largest shift of a frame against the first
};

/// kNearest: the frame received nearest `middle_ns`. kMean: the mean of the frames received in
/// [begin_ns, end_ns), refused when a frame is shifted by more than options.max_image_shift_px.
ChosenImage chooseImage(Bag& bag, const std::string& topic, const std::string& type, std::int64_t begin_ns,
                        std::int64_t end_ns, std::int64_t middle_ns, const ImportOptions& options);

/// Writes the image into `dir` (image.png, or the compressed file's own bytes as image.jpg/.png);
/// returns the file name.
std::string writeImageFile(const ImageMessage& image, const std::filesystem::path& dir);

/// The camera model of a CameraInfo for an image of width x height. Refuses skew, binning, a region
/// of interest, a size other than the image's and distortion models the core does not have.
CameraModel cameraFromInfo(const CameraInfoMessage& info, int width, int height);

}  // namespace mfcalib::bag
