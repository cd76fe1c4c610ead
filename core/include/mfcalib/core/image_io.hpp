#pragma once
// Image files through OpenImageIO (PNG, JPEG, TIFF, EXR, ...). Kept in core so every component
// reads images the same way and a file that does not decode gets the same one-line message.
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

/// Grey conversion (Rec. 601 luma) of an 8-bit image; returns the input when it is already grey.
Image8 toGrey(const Image8& image);

}  // namespace mfcalib
