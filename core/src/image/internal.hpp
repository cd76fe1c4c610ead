#pragma once
// Checks io.cpp runs before handing a file to a codec (png_check.cpp), and core's own decoder of
// the PNGs it can decode exactly (png_decode.cpp).
#include <filesystem>
#include <vector>

#include "mfcalib/core/image_io.hpp"

namespace mfcalib::detail {

/// True when the file (a regular file: the caller checked) starts with the 8-byte PNG signature.
bool hasPngSignature(const std::filesystem::path& file);
/// Width, height and decoded channels from a PNG's IHDR (the first 33 bytes); false when they are
/// not there or make no sense.
bool pngHeader(const std::filesystem::path& file, int* width, int* height, int* channels);
/// Walks the chunks (length, type, CRC) up to IEND and inflates the image data to the exact size
/// the IHDR implies; throws mfcalib::Error("FILE: truncated PNG ...") or ("FILE: corrupt PNG ...").
/// An IHDR declaring more than `max_pixels` pixels is refused before anything is inflated.
/// With `header`, also hands back the IHDR's fields; with `inflated`, the inflated (still
/// filtered) image data.
struct PngHeader {
  int width = 0, height = 0, bit_depth = 0, colour_type = 0, interlace = 0;
};
void checkPngStructure(const std::filesystem::path& file, double max_pixels, PngHeader* header = nullptr,
                       std::vector<unsigned char>* inflated = nullptr);

/// True for the PNGs core decodes itself: 8-bit grey or RGB, not interlaced. Their samples are
/// exactly what any decoder gives (no alpha to associate, no palette, no bit depth to scale).
bool isPlainPng(const PngHeader& png);
/// Undoes the row filters of a plain PNG's `inflated` data (PNG specification, section 9) into
/// `out`; throws mfcalib::Error("FILE: corrupt PNG ...") on an unknown filter type.
void decodePlainPng(const std::filesystem::path& file, const PngHeader& png, const std::vector<unsigned char>& inflated,
                    Image8* out);

}  // namespace mfcalib::detail
