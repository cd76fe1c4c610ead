#pragma once
// Checks io.cpp runs before handing a file to OpenImageIO (png_check.cpp).
#include <filesystem>

namespace mfcalib::detail {

/// True when the file starts with the 8-byte PNG signature.
bool hasPngSignature(const std::filesystem::path& file);
/// Walks the chunks (length, type, CRC) up to IEND; throws mfcalib::Error("FILE: truncated PNG ...")
/// or ("FILE: corrupt PNG ...").
void checkPngStructure(const std::filesystem::path& file);

}  // namespace mfcalib::detail
