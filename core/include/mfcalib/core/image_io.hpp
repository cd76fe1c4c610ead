#pragma once
// Image files (PNG, JPEG, TIFF, EXR, ...). Kept in core so every component reads images the same
// way and a file that does not decode gets the same one-line message. 8-bit grey and RGB PNGs (what
// the simulator writes and most cameras export) are decoded by core itself; everything else goes
// through OpenImageIO (and OpenCV's imdecode for images held in memory) in a module core loads on
// first use (src/image/codecs_api.hpp says why).
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace mfcalib {

struct ImageInfo {
  int width = 0;
  int height = 0;
  int channels = 0;
  int bits_per_channel = 8;
  std::string format;  ///< "png", "jpeg", "openexr", ...
};

/// 8-bit image, row-major, channels interleaved (1 = grey, 3 = RGB, 4 = RGBA).
struct Image8 {
  int width = 0;
  int height = 0;
  int channels = 0;
  std::vector<std::uint8_t> data;
  std::uint8_t at(int x, int y, int c = 0) const { return data[(static_cast<size_t>(y) * width + x) * channels + c]; }
};

/// Float image (depth, object ids), row-major, interleaved.
struct ImageF {
  int width = 0;
  int height = 0;
  int channels = 0;
  std::vector<float> data;
};

/// Reads the header only. Throws mfcalib::Error("FILE: ...") when it cannot be opened or decoded.
ImageInfo readImageInfo(const std::filesystem::path& file);
/// Decodes the whole image to 8 bits per channel (16-bit and float inputs are scaled).
Image8 readImage8(const std::filesystem::path& file);
ImageF readImageF(const std::filesystem::path& file);

/// Writers (atomic: temporary name, then rename). The format follows the extension.
/// `png_compression_level` 0-9 sets a PNG's zlib level (1: about 5 % larger files, written several
/// times faster than at the writer's default); below 0 keeps the default. Other formats ignore it.
void writeImage8(const std::filesystem::path& file, const Image8& image, int png_compression_level = -1);
/// 16-bit PNG/TIFF from `data` (width*height*channels values).
void writeImage16(const std::filesystem::path& file, int width, int height, int channels,
                  const std::vector<std::uint16_t>& data);
/// Float EXR/TIFF.
void writeImageF(const std::filesystem::path& file, const ImageF& image);

/// A PNG file in memory (8-bit); `png_compression_level` as for writeImage8.
std::vector<unsigned char> encodePng(const std::string& name, const Image8& image, int png_compression_level);

/// An image file held in memory (a ROS CompressedImage), decoded as OpenCV's
/// imdecode(IMREAD_UNCHANGED) does: 8 or 16 bits per channel, colour in B G R (A) order.
struct DecodedImage {
  int width = 0;
  int height = 0;
  int channels = 0;
  int bits = 8;                    ///< 8 or 16 (then two bytes per sample, native order)
  std::vector<std::uint8_t> data;  ///< row-major, channels interleaved
};
/// Throws mfcalib::Error("image does not decode") when it cannot.
DecodedImage decodeImageBytes(const std::uint8_t* bytes, std::size_t size);

/// Grey conversion (Rec. 601 luma) of an 8-bit image; returns the input when it is already grey.
Image8 toGrey(const Image8& image);

}  // namespace mfcalib
