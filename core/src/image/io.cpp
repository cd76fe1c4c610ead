#include "mfcalib/core/image_io.hpp"

#include <OpenImageIO/imageio.h>

#include <cmath>

#include "mfcalib/core/atomic_file.hpp"
#include "image/internal.hpp"
#include "mfcalib/core/error.hpp"

namespace mfcalib {

namespace fs = std::filesystem;
namespace OIIO = OIIO_NAMESPACE;

namespace {

// A camera image larger than this is refused before its pixels are allocated (a corrupt header
// can declare any size): 2^28 pixels is 16384 x 16384, far beyond any calibration camera.
constexpr double kMaxImagePixels = 268435456.0;

std::unique_ptr<OIIO::ImageInput> openImage(const fs::path& file) {
  if (!fs::exists(file)) throw Error(file, "image file does not exist");
  if (fs::is_directory(file)) throw Error(file, "is a folder, not an image file");
  if (detail::hasPngSignature(file)) detail::checkPngStructure(file);  // else libpng prints to stderr
  auto in = OIIO::ImageInput::open(file.string());
  if (!in) {
    std::string why = OIIO::geterror();
    if (why.empty()) why = "unknown reason";
    throw Error(file, "image does not decode (" + why.substr(0, why.find('\n')) + ")");
  }
  const auto& spec = in->spec();
  if (spec.width <= 0 || spec.height <= 0 || spec.nchannels <= 0)
    throw Error(file, "image has no pixels");
  if (double(spec.width) * spec.height > kMaxImagePixels || spec.nchannels > 64)
    throw Error(file, "image declares " + std::to_string(spec.width) + "x" + std::to_string(spec.height) + "x" +
                          std::to_string(spec.nchannels) + ": too large for a camera image");
  return in;
}

template <typename T>
void readPixels(const fs::path& file, OIIO::ImageInput& in, OIIO::TypeDesc type, std::vector<T>* out) {
  const auto& spec = in.spec();
  out->resize(static_cast<size_t>(spec.width) * spec.height * spec.nchannels);
  if (!in.read_image(0, 0, 0, spec.nchannels, type, out->data())) {
    std::string why = in.geterror();
    throw Error(file, "image is truncated or corrupt (" + why.substr(0, why.find('\n')) + ")");
  }
}

void writeWithOiio(const fs::path& file, int width, int height, int channels, OIIO::TypeDesc type,
                   const void* data) {
  writeFileAtomic(file, [&](const fs::path& tmp) {
    // By file name: OIIO looks the writer up by extension without the dot (".png" is not found).
    auto out = OIIO::ImageOutput::create(file.filename().string());
    if (!out) throw Error(file, "no image writer for extension '" + file.extension().string() + "'");
    OIIO::ImageSpec spec(width, height, channels, type);
    if (!out->open(tmp.string(), spec) || !out->write_image(type, data) || !out->close())
      throw Error(file, "cannot write image (" + out->geterror() + ")");
  });
}

}  // namespace

ImageInfo readImageInfo(const fs::path& file) {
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

Image8 readImage8(const fs::path& file) {
  auto in = openImage(file);
  Image8 img;
  img.width = in->spec().width;
  img.height = in->spec().height;
  img.channels = in->spec().nchannels;
  readPixels(file, *in, OIIO::TypeDesc::UINT8, &img.data);
  return img;
}

ImageF readImageF(const fs::path& file) {
  auto in = openImage(file);
  ImageF img;
  img.width = in->spec().width;
  img.height = in->spec().height;
  img.channels = in->spec().nchannels;
  readPixels(file, *in, OIIO::TypeDesc::FLOAT, &img.data);
  return img;
}

void writeImage8(const fs::path& file, const Image8& image) {
  if (image.data.size() != static_cast<size_t>(image.width) * image.height * image.channels)
    throw Error(file, "image buffer size does not match its dimensions");
  writeWithOiio(file, image.width, image.height, image.channels, OIIO::TypeDesc::UINT8, image.data.data());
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
