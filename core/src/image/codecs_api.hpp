#pragma once
// The table of functions the image-codec module (core/codecs, libmfcalib_codecs.so) hands to core.
// OpenImageIO and OpenCV's imgcodecs pull in about 260 shared libraries whose loading and
// relocation take 0.3-0.4 s of every process start on the reference machine; most runs never
// need them (a calibration decodes its PNG with core's own decoder, png_decode.cpp), so core
// loads the module with dlopen the first time an image needs them (codecs.cpp).
//
// Every function returns an empty string on success and the codec's one-line error otherwise;
// nothing is thrown across the module boundary.
#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "mfcalib/core/image_io.hpp"

namespace mfcalib::detail {

enum class PixelType : int { kUint8 = 0, kUint16 = 1, kFloat = 2 };

/// width, height, channels -> "" (fine) or the whole error message.
using SizeCheck = std::function<std::string(int, int, int)>;

struct CodecsApi {
  int abi_version;  ///< kCodecsAbiVersion of the module's build
  /// Header only: size, channels, bits per channel, format name.
  std::string (*read_info)(const std::string& file, ImageInfo* info);
  /// Decodes every pixel to 8 bits / float per channel (scaled as OpenImageIO converts). `check`
  /// sees the declared size before any pixel is decoded; its non-empty answer is returned as is.
  std::string (*read_image8)(const std::string& file, const SizeCheck& check, Image8* out);
  std::string (*read_imagef)(const std::string& file, const SizeCheck& check, ImageF* out);
  /// Writes `data` to `tmp`; the writer is chosen by `name_for_format`'s extension.
  std::string (*write)(const std::string& name_for_format, const std::string& tmp, int width, int height, int channels,
                       PixelType type, const void* data, int png_compression_level);
  /// A PNG in memory (the scene generator's textures).
  std::string (*encode_png)(const std::string& name, int width, int height, int channels, const std::uint8_t* data,
                            int png_compression_level, std::vector<unsigned char>* out);
  /// An image file held in memory, as OpenCV's imdecode(IMREAD_UNCHANGED) decodes it.
  std::string (*decode_bytes)(const std::uint8_t* bytes, std::size_t size, DecodedImage* out);
};

constexpr int kCodecsAbiVersion = 1;

/// The module's one exported symbol, extern "C" `mfcalib_codecs_api`, has this type.
using CodecsEntry = const CodecsApi* (*)();

/// The module, loaded on first use; throws mfcalib::Error naming the module when it cannot be.
const CodecsApi& codecs();

}  // namespace mfcalib::detail
