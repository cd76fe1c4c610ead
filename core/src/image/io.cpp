#include "mfcalib/core/image_io.hpp"

#include <OpenImageIO/imageio.h>

#include <cmath>

#include "mfcalib/core/atomic_file.hpp"
#include "image/internal.hpp"
#include "mfcalib/core/error.hpp"
#include "mfcalib/core/text_limits.hpp"

namespace mfcalib {

namespace fs = std::filesystem;
namespace OIIO = OIIO_NAMESPACE;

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

std::string firstLine(const std::string& s) {
  std::string line = s.substr(0, s.find('\n'));
  return line.empty() ? std::string("unknown reason") : line;
}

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

std::unique_ptr<OIIO::ImageInput> openImage(const fs::path& file) {
  // Only regular files: a FIFO would hang OIIO's open, /dev/zero would be read without end.
  const double file_bytes = static_cast<double>(regularFileSize(file, "an image file"));
  if (file_bytes == 0) throw Error(file, "image file is empty");
  if (detail::hasPngSignature(file)) {  // checked by us first, else libpng prints to stderr
    int w = 0, h = 0, c = 0;
    if (detail::pngHeader(file, &w, &h, &c)) checkDeclaredSize(file, w, h, c, file_bytes);
    detail::checkPngStructure(file, kMaxImagePixels);
  }
  auto in = OIIO::ImageInput::open(file.string());
  if (!in) throw Error(file, "image does not decode (" + firstLine(OIIO::geterror()) + ")");
  const auto& spec = in->spec();
  checkDeclaredSize(file, spec.width, spec.height, spec.nchannels, file_bytes);
  return in;
}

template <typename T>
void readPixels(const fs::path& file, OIIO::ImageInput& in, OIIO::TypeDesc type, std::vector<T>* out) {
  const auto& spec = in.spec();
  out->resize(static_cast<size_t>(spec.width) * spec.height * spec.nchannels);
  if (!in.read_image(0, 0, 0, spec.nchannels, type, out->data()))
    throw Error(file, "image is truncated or corrupt (" + firstLine(in.geterror()) + ")");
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
    auto in = OIIO::ImageInput::open(tmp.string());
    if (!in) throw Error(tmp, "does not decode (" + firstLine(OIIO::geterror()) + ")");
    const auto& spec = in->spec();
    if (spec.width != width || spec.height != height || spec.nchannels != channels)
      throw Error(tmp, "reads back as " + dims(spec.width, spec.height, spec.nchannels));
    std::vector<float> pixels;
    readPixels(tmp, *in, OIIO::TypeDesc::FLOAT, &pixels);
  } catch (const Error& e) {
    throw Error(file, std::string("cannot write image: what was written does not read back (disk full?): ") + e.what());
  }
}

void writeWithOiio(const fs::path& file, int width, int height, int channels, OIIO::TypeDesc type,
                   const void* data, int png_compression_level = -1) {
  writeFileAtomic(file, [&](const fs::path& tmp) {
    // By file name: OIIO looks the writer up by extension without the dot (".png" is not found).
    auto out = OIIO::ImageOutput::create(file.filename().string());
    if (!out) throw Error(file, "no image writer for extension '" + file.extension().string() + "'");
    OIIO::ImageSpec spec(width, height, channels, type);
    if (png_compression_level >= 0) spec.attribute("png:compressionLevel", png_compression_level);
    // OpenEXR's writer stamps the write time (capDate) when DateTime is not set: same inputs must
    // give the same bytes, so it is set, empty.
    spec.attribute("DateTime", "");
    if (!out->open(tmp.string(), spec) || !out->write_image(type, data) || !out->close())
      throw Error(file, "cannot write image (" + firstLine(out->geterror()) + ")");
    out.reset();
    verifyWritten(file, tmp, width, height, channels);
  });
}

ImageInfo readInfo(const fs::path& file) {
  auto in = openImage(file);
  const auto& spec = in->spec();
  ImageInfo info;
  info.width = spec.width;
  info.height = spec.height;
  info.channels = spec.nchannels;
  info.bits_per_channel = static_cast<int>(spec.format.size() * 8);
  info.format = in->format_name();
  return info;
}

Image8 readAs8(const fs::path& file) {
  auto in = openImage(file);
  Image8 img;
  img.width = in->spec().width;
  img.height = in->spec().height;
  img.channels = in->spec().nchannels;
  readPixels(file, *in, OIIO::TypeDesc::UINT8, &img.data);
  return img;
}

ImageF readAsF(const fs::path& file) {
  auto in = openImage(file);
  ImageF img;
  img.width = in->spec().width;
  img.height = in->spec().height;
  img.channels = in->spec().nchannels;
  readPixels(file, *in, OIIO::TypeDesc::FLOAT, &img.data);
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
  writeWithOiio(file, image.width, image.height, image.channels, OIIO::TypeDesc::UINT8, image.data.data(),
                png_compression_level);
}

void writeImage16(const fs::path& file, int width, int height, int channels, const std::vector<std::uint16_t>& data) {
  if (data.size() != static_cast<size_t>(width) * height * channels)
    throw Error(file, "image buffer size does not match its dimensions");
  writeWithOiio(file, width, height, channels, OIIO::TypeDesc::UINT16, data.data());
}

void writeImageF(const fs::path& file, const ImageF& image) {
  if (image.data.size() != static_cast<size_t>(image.width) * image.height * image.channels)
    throw Error(file, "image buffer size does not match its dimensions");
  writeWithOiio(file, image.width, image.height, image.channels, OIIO::TypeDesc::FLOAT, image.data.data());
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
