#include "import/camera_import.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "mfcalib/core/atomic_file.hpp"
#include "mfcalib/core/error.hpp"
#include "mfcalib/core/image_io.hpp"

namespace mfcalib::bag {

namespace fs = std::filesystem;

namespace {

// A frame as floating-point RGB/grey (values in the image's own units: 0-255 or 0-65535).
cv::Mat toFloat(const ImageMessage& m, const fs::path& bag, const std::string& topic, int* bits) {
  if (m.compressed()) {
    DecodedImage d;
    try {
      d = decodeImageBytes(m.file_bytes.data(), m.file_bytes.size());
    } catch (const Error&) {
      throw Error(bag, "topic " + topic + ": a CompressedImage does not decode");
    }
    cv::Mat img = cv::Mat(d.height, d.width, CV_MAKETYPE(d.bits == 16 ? CV_16U : CV_8U, d.channels), d.data.data()).clone();
    if (img.channels() == 3) cv::cvtColor(img, img, cv::COLOR_BGR2RGB);
    if (img.channels() == 4) cv::cvtColor(img, img, cv::COLOR_BGRA2RGB);
    *bits = img.depth() == CV_16U ? 16 : 8;
    cv::Mat f;
    img.convertTo(f, CV_MAKETYPE(CV_64F, img.channels()));
    return f;
  }
  *bits = m.bits;
  const int type = m.bits == 16 ? CV_MAKETYPE(CV_16U, m.channels) : CV_MAKETYPE(CV_8U, m.channels);
  const cv::Mat img(m.height, m.width, type, const_cast<std::uint8_t*>(m.pixels.data()));
  cv::Mat f;
  img.convertTo(f, CV_MAKETYPE(CV_64F, m.channels));
  return f;
}

// Single-channel float32, what phaseCorrelate and cvtColor take.
cv::Mat grey(const cv::Mat& f) {
  cv::Mat f32, g;
  f.convertTo(f32, CV_MAKETYPE(CV_32F, f.channels()));
  if (f32.channels() == 1) return f32;
  cv::cvtColor(f32, g, cv::COLOR_RGB2GRAY);
  return g;
}

ImageMessage decodeAt(Bag& bag, const std::string& topic, const std::string& type, std::int64_t t) {
  ImageMessage out;
  bool found = false;
  bag.read(topic, t, t + 1, [&](std::int64_t, const std::uint8_t* d, std::size_t n) {
    if (found) return;
    try {
      out = decodeImage(type, d, n, bag.dialect());
    } catch (const Error& e) {
      throw Error(bag.path(), "topic " + topic + ": " + e.what());
    }
    found = true;
  });
  if (!found) throw Error(bag.path(), "topic " + topic + ": the indexed image message is missing");
  return out;
}

}  // namespace

ChosenImage chooseImage(Bag& bag, const std::string& topic, const std::string& type, std::int64_t begin_ns,
                        std::int64_t end_ns, std::int64_t middle_ns, const ImportOptions& o) {
  const std::vector<std::int64_t> times = bag.times(topic);
  if (times.empty()) throw Error(bag.path(), "topic " + topic + " has no messages");
  ChosenImage c;
  if (o.image == ImportOptions::ImageChoice::kNearest) {
    c.time_ns = *std::min_element(times.begin(), times.end(), [&](std::int64_t a, std::int64_t b) {
      return std::llabs(a - middle_ns) < std::llabs(b - middle_ns);
    });
    c.image = decodeAt(bag, topic, type, c.time_ns);
    return c;
  }
  // The mean of the window's frames: noise falls as 1/sqrt(frames) when nothing moved.
  cv::Mat sum, first_grey;
  ImageMessage first;
  int bits = 8;
  c.averaged = 0;
  bag.read(topic, begin_ns, end_ns, [&](std::int64_t t, const std::uint8_t* d, std::size_t n) {
    ImageMessage m;
    try {
      m = decodeImage(type, d, n, bag.dialect());
    } catch (const Error& e) {
      throw Error(bag.path(), "topic " + topic + ": " + e.what());
    }
    int frame_bits = 8;
    const cv::Mat f = toFloat(m, bag.path(), topic, &frame_bits);
    if (c.averaged == 0) {
      sum = f.clone();
      first_grey = grey(f);
      first = m;
      bits = frame_bits;
      c.time_ns = t;
    } else {
      if (f.size() != sum.size() || f.channels() != sum.channels() || frame_bits != bits)
        throw Error(bag.path(), "topic " + topic + ": the frames change size or channels within the window");
      // The shift of this frame against the first (sub-pixel, phase correlation): a static camera's
      // frames differ by noise only.
      const cv::Point2d shift = cv::phaseCorrelate(first_grey, grey(f));
      const double s = std::hypot(shift.x, shift.y);
      c.max_shift_px = std::max(c.max_shift_px, s);
      if (s > o.max_image_shift_px) {
        char buf[200];
        std::snprintf(buf, sizeof(buf), "the camera moved during the window: the frame at %.3f s is shifted by %.2f px from the first (the bound is %.2f px); take one frame instead",
                      1e-9 * static_cast<double>(t - bag.startNs()), s, o.max_image_shift_px);
        throw Error(bag.path(), "topic " + topic + ": " + buf);
      }
      sum += f;
    }
    ++c.averaged;
  });
  if (c.averaged == 0) throw Error(bag.path(), "topic " + topic + " has no frame inside the LiDAR window to average");
  cv::Mat mean;
  sum.convertTo(mean, CV_MAKETYPE(bits == 16 ? CV_16U : CV_8U, sum.channels()), 1.0 / c.averaged);  // rounds
  ImageMessage& m = c.image;
  m.header = first.header;
  m.encoding = first.encoding;
  m.width = mean.cols;
  m.height = mean.rows;
  m.channels = mean.channels();
  m.bits = bits;
  const std::size_t bytes = mean.total() * mean.elemSize();
  m.pixels.assign(mean.data, mean.data + bytes);
  return c;
}

std::string writeImageFile(const ImageMessage& m, const fs::path& dir) {
  if (m.compressed()) {
    const std::string name = "image" + m.file_extension;
    writeTextAtomic(dir / name, std::string(m.file_bytes.begin(), m.file_bytes.end()));
    return name;
  }
  if (m.bits == 16) {
    std::vector<std::uint16_t> v(m.pixels.size() / 2);
    for (std::size_t i = 0; i < v.size(); ++i) v[i] = static_cast<std::uint16_t>(m.pixels[2 * i] | (m.pixels[2 * i + 1] << 8));
    writeImage16(dir / "image.png", m.width, m.height, m.channels, v);
  } else {
    Image8 img;
    img.width = m.width;
    img.height = m.height;
    img.channels = m.channels;
    img.data = m.pixels;
    writeImage8(dir / "image.png", img);
  }
  return "image.png";
}

CameraModel cameraFromInfo(const CameraInfoMessage& info, int width, int height) {
  if (info.binning_x > 1 || info.binning_y > 1)
    throw Error("CameraInfo with binning " + std::to_string(info.binning_x) + "x" + std::to_string(info.binning_y) + " is not read");
  const bool full_roi = info.roi_width == 0 || info.roi_height == 0 ||
                        (info.roi_x_offset == 0 && info.roi_y_offset == 0 && info.roi_width == info.width &&
                         info.roi_height == info.height);
  if (!full_roi) throw Error("CameraInfo with a region of interest is not read");
  if ((info.width || info.height) && (static_cast<int>(info.width) != width || static_cast<int>(info.height) != height))
    throw Error("the image is " + std::to_string(width) + "x" + std::to_string(height) + " but the CameraInfo says " +
                std::to_string(info.width) + "x" + std::to_string(info.height));
  const auto& K = info.K;
  if (K[1] != 0.0) throw Error("CameraInfo K has skew, which no camera model here has");
  if (K[3] != 0.0 || K[6] != 0.0 || K[7] != 0.0 || K[8] != 1.0) throw Error("CameraInfo K is not [fx 0 cx; 0 fy cy; 0 0 1]");
  CameraModel cam;
  cam.width = width;
  cam.height = height;
  cam.fx = K[0];
  cam.fy = K[4];
  cam.cx = K[2];
  cam.cy = K[5];
  const std::string& dm = info.distortion_model;
  std::vector<double> d = info.D;
  const bool all_zero = std::all_of(d.begin(), d.end(), [](double v) { return v == 0.0; });
  if (dm.empty() || dm == "none") {
    if (!all_zero) throw Error("CameraInfo has distortion coefficients but no distortion_model");
    cam.model = DistortionModel::kNone;
    d.clear();
  } else if (dm == "plumb_bob") {
    if (d.size() == 4) d.push_back(0.0);
    cam.model = DistortionModel::kPlumbBob;
  } else if (dm == "rational_polynomial") {
    // OpenCV's 12- and 14-term models extend the 8 terms; only zeros may follow them.
    if (d.size() > 8 && std::all_of(d.begin() + 8, d.end(), [](double v) { return v == 0.0; })) d.resize(8);
    cam.model = DistortionModel::kRationalPolynomial;
  } else if (dm == "equidistant") {
    cam.model = DistortionModel::kEquidistant;
  } else {
    throw Error("CameraInfo distortion_model '" + dm + "' is not read (plumb_bob, rational_polynomial, equidistant are)");
  }
  if (static_cast<int>(d.size()) != distortionSize(cam.model))
    throw Error("CameraInfo " + dm + " has " + std::to_string(d.size()) + " distortion coefficients, expected " +
                std::to_string(distortionSize(cam.model)));
  cam.distortion = d;
  cam.check();
  return cam;
}

}  // namespace mfcalib::bag
