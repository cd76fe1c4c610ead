#include "mfcalib/core/image_io.hpp"

#include <cmath>

#include "mfcalib/core/atomic_file.hpp"
#include "image/codecs_api.hpp"
#include "image/internal.hpp"
#include "mfcalib/core/error.hpp"
#include "mfcalib/core/text_limits.hpp"

namespace mfcalib {

namespace fs = std::filesystem;
using detail::PngHeader;

namespace {

// A camera image larger than this is refused before its pixels are allocated (a corrupt header
// can declare any size): 2^28 pixels is 16384 x 16384, far beyond any calibration camera, and the
// same bound holds for samples (pixels x channels), so that channels cannot multiply it.
constexpr double kMaxImagePixels = 268435456.0;
constexpr double kMaxImageSamples = 268435456.0;
constexpr int kMaxImageChannels = 16;
// Compressed formats let a small file declare a huge image of one colour (a PNG of one flat
// colour deflates about 1000:1). Above 2^23 samples (2.8 Mpx RGB, about 8 MB decoded) the image
// must not decode to more than 32 bytes per byte of file: real photographs compress 2-20:1, the
// simulator's PNGs 2-3:1.
constexpr double kBombFreeSamples = 8388608.0;
constexpr double kMaxSamplesPerFileByte = 32.0;

std::string dims(int w, int h, int c) { return std::to_string(w) + "x" + std::to_string(h) + "x" + std::to_string(c); }

// Before any pixel is decoded (or, for PNG, inflated): the declared size against the limits above.
void checkDeclaredSize(const fs::path& file, int width, int height, int channels, double file_bytes) {
  if (width <= 0 || height <= 0 || channels <= 0) throw Error(file, "image has no pixels");
  const double pixels = double(width) * height, samples = pixels * channels;
  if (pixels > kMaxImagePixels || samples > kMaxImageSamples || channels > kMaxImageChannels)
    throw Error(file, "image declares " + dims(width, height, channels) + ": too large for a camera image");
  if (samples > kBombFreeSamples && samples > kMaxSamplesPerFileByte * file_bytes)
    throw Error(file, "image declares " + dims(width, height, channels) + " from only " +
                          std::to_string(static_cast<long long>(file_bytes)) +
                          " bytes of file: refused as a decompression bomb (no camera image compresses this well)");
}

// Before a codec sees the file: only regular files (a FIFO would hang a codec's open, /dev/zero
// would be read without end), not empty, and a PNG's structure checked by us first (else libpng
// prints to stderr). Returns the file's size; a PNG's header goes to `png` (`png_data`: its
// inflated data too).
double checkFile(const fs::path& file, bool* is_png, PngHeader* png = nullptr, std::vector<unsigned char>* png_data = nullptr) {
  const double file_bytes = static_cast<double>(regularFileSize(file, "an image file"));
  if (file_bytes == 0) throw Error(file, "image file is empty");
  *is_png = detail::hasPngSignature(file);
  if (*is_png) {
    int w = 0, h = 0, c = 0;
    if (detail::pngHeader(file, &w, &h, &c)) checkDeclaredSize(file, w, h, c, file_bytes);
    detail::checkPngStructure(file, kMaxImagePixels, png, png_data);
  }
  return file_bytes;
}

detail::SizeCheck declaredSizeCheck(const fs::path& file, double file_bytes) {
  return [file, file_bytes](int w, int h, int c) -> std::string {
    try {
      checkDeclaredSize(file, w, h, c, file_bytes);
    } catch (const Error& e) {
      return e.what();
    }
    return "";
  };
}

// A codec's error: the message as it stands when it already names the file (it came from our own
// checks), else prefixed with the file.
[[noreturn]] void codecError(const fs::path& file, const std::string& why) {
  if (why.rfind(file.string() + ":", 0) == 0) throw Error(why);
  throw Error(file, why);
}

// A writer that cannot write (a full disk) does not always say so: read the file back before it
// gets its final name. PNG through our own check, the rest through a full decode.
void verifyWritten(const fs::path& file, const fs::path& tmp, int width, int height, int channels) {
  std::error_code ec;
  if (fs::file_size(tmp, ec) == 0 || ec) throw Error(file, "cannot write image (nothing was written: disk full?)");
  try {
    if (detail::hasPngSignature(tmp)) {
      detail::checkPngStructure(tmp, kMaxImagePixels);
      return;
    }
    ImageF back;
    const std::string why = detail::codecs().read_imagef(tmp.string(), [](int, int, int) { return std::string(); }, &back);
    if (!why.empty()) codecError(tmp, why);
    if (back.width != width || back.height != height || back.channels != channels)
      throw Error(tmp, "reads back as " + dims(back.width, back.height, back.channels));
  } catch (const Error& e) {
    throw Error(file, std::string("cannot write image: what was written does not read back (disk full?): ") + e.what());
  }
}

void writeWithCodec(const fs::path& file, int width, int height, int channels, detail::PixelType type, const void* data,
                    int png_compression_level = -1) {
  const detail::CodecsApi& codecs = detail::codecs();
  writeFileAtomic(file, [&](const fs::path& tmp) {
    const std::string why =
        codecs.write(file.filename().string(), tmp.string(), width, height, channels, type, data, png_compression_level);
    if (!why.empty()) codecError(file, why);
    verifyWritten(file, tmp, width, height, channels);
  });
}

ImageInfo readInfo(const fs::path& file) {
  PngHeader png;
  bool is_png = false;
  const double file_bytes = checkFile(file, &is_png, &png);
  ImageInfo info;
  if (is_png && detail::isPlainPng(png)) {
    info.width = png.width;
    info.height = png.height;
    info.channels = png.colour_type == 2 ? 3 : 1;
    info.bits_per_channel = 8;
    info.format = "png";
    return info;
  }
  const std::string why = detail::codecs().read_info(file.string(), &info);
  if (!why.empty()) codecError(file, why);
  checkDeclaredSize(file, info.width, info.height, info.channels, file_bytes);
  return info;
}

Image8 readAs8(const fs::path& file) {
  PngHeader png;
  std::vector<unsigned char> inflated;
  bool is_png = false;
  const double file_bytes = checkFile(file, &is_png, &png, &inflated);
  Image8 img;
  if (is_png && detail::isPlainPng(png)) {
    detail::decodePlainPng(file, png, inflated, &img);
    return img;
  }
  std::vector<unsigned char>().swap(inflated);  // the codec decodes it again: do not hold this copy meanwhile
  const std::string why = detail::codecs().read_image8(file.string(), declaredSizeCheck(file, file_bytes), &img);
  if (!why.empty()) codecError(file, why);
  return img;
}

ImageF readAsF(const fs::path& file) {
  bool is_png = false;
  const double file_bytes = checkFile(file, &is_png);
  ImageF img;
  const std::string why = detail::codecs().read_imagef(file.string(), declaredSizeCheck(file, file_bytes), &img);
  if (!why.empty()) codecError(file, why);
  return img;
}

}  // namespace

ImageInfo readImageInfo(const fs::path& file) {
  return withFileErrors(file, [&] { return readInfo(file); });
}

Image8 readImage8(const fs::path& file) {
  return withFileErrors(file, [&] { return readAs8(file); });
}

ImageF readImageF(const fs::path& file) {
  return withFileErrors(file, [&] { return readAsF(file); });
}

void writeImage8(const fs::path& file, const Image8& image, int png_compression_level) {
  if (image.data.size() != static_cast<size_t>(image.width) * image.height * image.channels)
    throw Error(file, "image buffer size does not match its dimensions");
  if (png_compression_level > 9) throw Error(file, "PNG compression level must be at most 9");
  writeWithCodec(file, image.width, image.height, image.channels, detail::PixelType::kUint8, image.data.data(),
                png_compression_level);
}

void writeImage16(const fs::path& file, int width, int height, int channels, const std::vector<std::uint16_t>& data) {
  if (data.size() != static_cast<size_t>(width) * height * channels)
    throw Error(file, "image buffer size does not match its dimensions");
  writeWithCodec(file, width, height, channels, detail::PixelType::kUint16, data.data());
}

void writeImageF(const fs::path& file, const ImageF& image) {
  if (image.data.size() != static_cast<size_t>(image.width) * image.height * image.channels)
    throw Error(file, "image buffer size does not match its dimensions");
  writeWithCodec(file, image.width, image.height, image.channels, detail::PixelType::kFloat, image.data.data());
}

std::vector<unsigned char> encodePng(const std::string& name, const Image8& image, int png_compression_level) {
  if (image.data.size() != static_cast<size_t>(image.width) * image.height * image.channels)
    throw Error(name + ": image buffer size does not match its dimensions");
  std::vector<unsigned char> out;
  const std::string why = detail::codecs().encode_png(name, image.width, image.height, image.channels, image.data.data(),
                                                      png_compression_level, &out);
  if (!why.empty()) throw Error(name + ": " + why);
  return out;
}

DecodedImage decodeImageBytes(const std::uint8_t* bytes, std::size_t size) {
  DecodedImage out;
  const std::string why = detail::codecs().decode_bytes(bytes, size, &out);
  if (!why.empty()) throw Error(why);
  return out;
}

Image8 toGrey(const Image8& image) {
  if (image.channels == 1) return image;
  Image8 g;
  g.width = image.width;
  g.height = image.height;
  g.channels = 1;
  g.data.resize(static_cast<size_t>(g.width) * g.height);
  for (size_t i = 0; i < g.data.size(); ++i) {
    const std::uint8_t* p = &image.data[i * image.channels];
    const double y = image.channels >= 3 ? 0.299 * p[0] + 0.587 * p[1] + 0.114 * p[2] : p[0];
    g.data[i] = static_cast<std::uint8_t>(std::lround(std::min(255.0, y)));
  }
  return g;
}

}  // namespace mfcalib
