#pragma once
// Small synthetic rig streams for the bag tests: a cloud spread like a Livox Avia's field (six lines,
// 70 x 77 deg), a textured image and a plumb-bob camera. Deterministic.
#include <unistd.h>

#include <filesystem>
#include <random>

#include "mfcalib/core/image_io.hpp"
#include "rig_bags.hpp"

namespace testbag {

/// The test process's folders, removed when it exits (the bags and captures take tens of MB).
struct TempDirs {
  std::vector<std::filesystem::path> dirs;
  ~TempDirs() {
    std::error_code ec;
    for (const auto& d : dirs) std::filesystem::remove_all(d, ec);
  }
};
inline TempDirs temp_dirs;

inline std::filesystem::path tempDir(const std::string& name) {
  const auto d = std::filesystem::temp_directory_path() / ("mfcalib_import_" + name + "_" + std::to_string(::getpid()));
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  temp_dirs.dirs.push_back(d);
  return d;
}

/// A textured image (blocks of random grey levels, smoothed by the block edges), w x h RGB.
inline mfcalib::Image8 texturedImage(int w, int h, int shift_x = 0, unsigned seed = 7) {
  std::mt19937 rng(seed);
  const int block = 8, bw = (w + 64) / block + 2, bh = h / block + 2;
  std::vector<std::uint8_t> level(static_cast<std::size_t>(bw) * bh);
  for (auto& v : level) v = static_cast<std::uint8_t>(rng() % 256);
  mfcalib::Image8 img;
  img.width = w;
  img.height = h;
  img.channels = 3;
  img.data.resize(static_cast<std::size_t>(w) * h * 3);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const int sx = x - shift_x + 32;  // a shifted view of the same texture
      const std::uint8_t v = level[static_cast<std::size_t>(y / block) * bw + sx / block];
      for (int c = 0; c < 3; ++c) img.data[(static_cast<std::size_t>(y) * w + x) * 3 + c] = static_cast<std::uint8_t>(v / (c + 1));
    }
  return img;
}

inline std::vector<std::uint8_t> pngOf(const mfcalib::Image8& img, const std::filesystem::path& dir) {
  const auto f = dir / "frame.png";
  mfcalib::writeImage8(f, img);
  return fileBytes(f);
}

inline mfcalib::CameraModel syntheticCamera(int w, int h) {
  mfcalib::CameraModel c;
  c.width = w;
  c.height = h;
  c.fx = 0.9 * w;
  c.fy = 0.9 * w + 0.5;
  c.cx = 0.5 * w - 0.25;
  c.cy = 0.5 * h + 0.125;
  c.model = mfcalib::DistortionModel::kPlumbBob;
  c.distortion = {-0.12, 0.06, 5e-4, -3e-4, 0.0};
  c.check();
  return c;
}

/// `seconds` of points at `rate` per second, six lines, within a 70 x 77 deg field, ranges 2-20 m.
inline mfcalib::PointCloud syntheticCloud(double seconds, double rate = 20000.0) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  mfcalib::PointCloud c;
  c.addField("channel", mfcalib::FieldType::kU8);
  c.addField("time", mfcalib::FieldType::kF64);
  const int n = static_cast<int>(seconds * rate);
  for (int i = 0; i < n; ++i) {
    double a, b;
    do {
      a = 2 * u(rng) - 1;
      b = 2 * u(rng) - 1;
    } while (a * a + b * b > 1);
    const double az = a * 35.2 * M_PI / 180, el = b * 38.6 * M_PI / 180, r = 2 + 18 * u(rng);
    c.points.emplace_back(static_cast<float>(r * std::cos(el) * std::cos(az)), static_cast<float>(r * std::cos(el) * std::sin(az)),
                          static_cast<float>(r * std::sin(el)));
    c.intensity.push_back(static_cast<float>(rng() % 256));
    c.field("channel")->values.push_back(i % 6);
    c.field("time")->values.push_back(i / rate);
  }
  return c;
}

constexpr std::int64_t kT0 = 1700000000LL * 1000000000LL + 123456789LL;  // a 2023 receive time

inline RigStreams syntheticStreams(const std::filesystem::path& dir, double seconds = 1.0) {
  const auto img = texturedImage(96, 72);
  return makeStreams(syntheticCloud(seconds), img, pngOf(img, dir), syntheticCamera(96, 72), kT0);
}

}  // namespace testbag
