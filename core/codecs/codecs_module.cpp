// The image-codec module (libmfcalib_codecs.so): OpenImageIO and OpenCV's imdecode behind the
// function table of core/src/image/codecs_api.hpp. Core loads it with dlopen the first time an
// image needs it, so that processes which never do (a calibration of a PNG capture) do not load
// the ~260 shared libraries these two pull in. No exception leaves this file: every entry returns
// "" or the codec's first error line, and core turns that into its one-line error.
#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imageio.h>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include <cstring>
#include <exception>

#include "image/codecs_api.hpp"

namespace {

namespace OIIO = OIIO_NAMESPACE;
using mfcalib::DecodedImage;
using mfcalib::Image8;
using mfcalib::ImageF;
using mfcalib::ImageInfo;
using mfcalib::detail::CodecsApi;
using mfcalib::detail::PixelType;
using mfcalib::detail::SizeCheck;

std::string firstLine(const std::string& s) {
  std::string line = s.substr(0, s.find('\n'));
  return line.empty() ? std::string("unknown reason") : line;
}

OIIO::TypeDesc oiioType(PixelType t) {
  switch (t) {
    case PixelType::kUint8: return OIIO::TypeDesc::UINT8;
    case PixelType::kUint16: return OIIO::TypeDesc::UINT16;
    case PixelType::kFloat: return OIIO::TypeDesc::FLOAT;
  }
  return OIIO::TypeDesc::UINT8;
}

template <class F>
std::string guarded(F&& f) {
  try {
    return f();
  } catch (const std::exception& e) {
    return firstLine(e.what());
  }
}

std::string readInfo(const std::string& file, ImageInfo* info) {
  return guarded([&]() -> std::string {
    auto in = OIIO::ImageInput::open(file);
    if (!in) return "image does not decode (" + firstLine(OIIO::geterror()) + ")";
    const auto& spec = in->spec();
    info->width = spec.width;
    info->height = spec.height;
    info->channels = spec.nchannels;
    info->bits_per_channel = static_cast<int>(spec.format.size() * 8);
    info->format = in->format_name();
    return "";
  });
}

// Opens, lets the caller check the declared size, then decodes every pixel as `type`.
template <class Img>
std::string readImage(const std::string& file, const SizeCheck& check, OIIO::TypeDesc type, Img* out) {
  return guarded([&]() -> std::string {
    auto in = OIIO::ImageInput::open(file);
    if (!in) return "image does not decode (" + firstLine(OIIO::geterror()) + ")";
    const auto& spec = in->spec();
    if (std::string bad = check(spec.width, spec.height, spec.nchannels); !bad.empty()) return bad;
    out->width = spec.width;
    out->height = spec.height;
    out->channels = spec.nchannels;
    out->data.resize(static_cast<std::size_t>(spec.width) * spec.height * spec.nchannels);
    if (!in->read_image(0, 0, 0, spec.nchannels, type, out->data.data()))
      return "image is truncated or corrupt (" + firstLine(in->geterror()) + ")";
    return "";
  });
}

std::string read8(const std::string& file, const SizeCheck& check, Image8* out) {
  return readImage(file, check, OIIO::TypeDesc::UINT8, out);
}

std::string readF(const std::string& file, const SizeCheck& check, ImageF* out) {
  return readImage(file, check, OIIO::TypeDesc::FLOAT, out);
}

std::string write(const std::string& name_for_format, const std::string& tmp, int width, int height, int channels,
                  PixelType type, const void* data, int png_compression_level) {
  return guarded([&]() -> std::string {
    // By file name: OIIO looks the writer up by extension without the dot (".png" is not found).
    auto out = OIIO::ImageOutput::create(name_for_format);
    if (!out) return "no image writer for '" + name_for_format + "'";
    OIIO::ImageSpec spec(width, height, channels, oiioType(type));
    if (png_compression_level >= 0) spec.attribute("png:compressionLevel", png_compression_level);
    // OpenEXR's writer stamps the write time (capDate) when DateTime is not set: same inputs must
    // give the same bytes, so it is set, empty.
    spec.attribute("DateTime", "");
    if (!out->open(tmp, spec) || !out->write_image(oiioType(type), data) || !out->close())
      return "cannot write image (" + firstLine(out->geterror()) + ")";
    return "";
  });
}

std::string encodePng(const std::string& name, int width, int height, int channels, const std::uint8_t* data,
                      int png_compression_level, std::vector<unsigned char>* out) {
  return guarded([&]() -> std::string {
    out->clear();
    OIIO::Filesystem::IOVecOutput proxy(*out);
    OIIO::ImageSpec spec(width, height, channels, OIIO::TypeDesc::UINT8);
    void* ptr = &proxy;
    spec.attribute("oiio:ioproxy", OIIO::TypeDesc::PTR, &ptr);
    if (png_compression_level >= 0) spec.attribute("png:compressionLevel", png_compression_level);
    auto writer = OIIO::ImageOutput::create(name);
    if (!writer || !writer->open(name, spec) || !writer->write_image(OIIO::TypeDesc::UINT8, data) || !writer->close())
      return "cannot encode '" + name + "' as PNG";
    return "";
  });
}

std::string decodeBytes(const std::uint8_t* bytes, std::size_t size, DecodedImage* out) {
  return guarded([&]() -> std::string {
    const cv::Mat in(1, static_cast<int>(size), CV_8U, const_cast<std::uint8_t*>(bytes));
    const cv::Mat img = cv::imdecode(in, cv::IMREAD_UNCHANGED);
    if (img.empty()) return "image does not decode";
    if (img.depth() != CV_8U && img.depth() != CV_16U) return "image has an unsupported sample type";
    out->width = img.cols;
    out->height = img.rows;
    out->channels = img.channels();
    out->bits = img.depth() == CV_16U ? 16 : 8;
    const std::size_t row = static_cast<std::size_t>(img.cols) * img.elemSize();
    out->data.resize(row * static_cast<std::size_t>(img.rows));
    for (int y = 0; y < img.rows; ++y) std::memcpy(out->data.data() + row * static_cast<std::size_t>(y), img.ptr(y), row);
    return "";
  });
}

const CodecsApi kApi{mfcalib::detail::kCodecsAbiVersion, &readInfo, &read8, &readF, &write, &encodePng, &decodeBytes};

}  // namespace

extern "C" __attribute__((visibility("default"))) const CodecsApi* mfcalib_codecs_api() { return &kApi; }
