#pragma once
// Checks io.cpp runs before handing a file to OpenImageIO (png_check.cpp).
#include <filesystem>

namespace mfcalib::detail {

/// True when the file (a regular file: the caller checked) starts with the 8-byte PNG signature.
bool hasPngSignature(const std::filesystem::path& file);
/// Width, height and decoded channels from a PNG's IHDR (the first 33 bytes); false when they are
/// not there or make no sense.
bool pngHeader(const std::filesystem::path& file, int* width, int* height, int* channels);
/// Walks the chunks (length, type, CRC) up to IEND and inflates the image data to the exact size
/// the IHDR implies; throws mfcalib::Error("FILE: truncated PNG ...") or ("FILE: corrupt PNG ...").
/// An IHDR declaring more than `max_pixels` pixels is refused before anything is inflated.
void checkPngStructure(const std::filesystem::path& file, double max_pixels);

}  // namespace mfcalib::detail
