// Point cloud file speed: writes and reads a cloud of the size the calibrator meets (default
// 7.2 M points, fields x y z intensity ring timestamp) in every format; then the simulator's
// layout (x y z intensity + 12 ground-truth fields, binary PCD) read whole, read with only the
// fields the calibrator uses, and read by PCL for comparison.
// Usage: bench_point_cloud_io [points] [folder]
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "mfcalib/core/point_cloud_io.hpp"

namespace {

double secondsSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

/// Process CPU time: on a shared, loaded machine it says more than the wall clock.
double cpuSeconds() { return static_cast<double>(std::clock()) / CLOCKS_PER_SEC; }

/// A cloud with the fields the simulator writes (x y z intensity label x0 y0 z0 xs ys zs object
/// echoes return_index channel time), 56 bytes a point in a binary PCD.
mfcalib::PointCloud simulatedLayout(std::size_t n) {
  using mfcalib::FieldType;
  mfcalib::PointCloud c;
  c.points.resize(n);
  c.intensity.resize(n);
  const std::pair<const char*, FieldType> fields[] = {
      {"label", FieldType::kU8}, {"x0", FieldType::kF32},     {"y0", FieldType::kF32},
      {"z0", FieldType::kF32},   {"xs", FieldType::kF32},     {"ys", FieldType::kF32},
      {"zs", FieldType::kF32},   {"object", FieldType::kU32}, {"echoes", FieldType::kU8},
      {"return_index", FieldType::kU8}, {"channel", FieldType::kU8}, {"time", FieldType::kF64}};
  for (const auto& [name, type] : fields) c.addField(name, type);
  for (std::size_t i = 0; i < n; ++i) {
    const float a = 1e-4f * static_cast<float>(i);
    c.points[i] = Eigen::Vector3f(10.0f * std::cos(a), 10.0f * std::sin(a), 0.5f);
    c.intensity[i] = static_cast<float>(i % 255);
    for (std::size_t k = 0; k < c.fields.size(); ++k)
      c.fields[k].values[i] = k == 11 ? 1e-8 * static_cast<double>(i) : static_cast<double>((i + k) % 6);
  }
  return c;
}

void benchSimulatedLayout(std::size_t n, const std::filesystem::path& dir) {
  const std::filesystem::path file = dir / "sim.pcd";
  mfcalib::writePcd(file, simulatedLayout(n));
  std::printf("%zu points, simulator layout (16 fields), binary PCD %.1f MB\n", n,
              static_cast<double>(std::filesystem::file_size(file)) / 1e6);
  auto time = [&](const char* name, auto read) {
    const auto t0 = std::chrono::steady_clock::now();
    const double c0 = cpuSeconds();
    const mfcalib::PointCloud c = read();
    std::printf("  %-34s %6.2f s (cpu %5.2f)  %zu points, %zu extra fields\n", name, secondsSince(t0),
                cpuSeconds() - c0, c.size(), c.fields.size());
  };
  time("ours, every field", [&] { return mfcalib::readPointCloud(file); });
  mfcalib::PointCloudReadOptions o;
  o.fields = std::vector<std::string>{"intensity", "ring"};
  time("ours, x y z intensity (ring)", [&] { return mfcalib::readPointCloud(file, o); });
  time("PCL (reference), every field", [&] { return mfcalib::readPcdWithPcl(file); });
  std::filesystem::remove(file);
}

}  // namespace

int main(int argc, char** argv) {
  namespace fs = std::filesystem;
  const std::size_t n = argc > 1 ? std::stoul(argv[1]) : 7'200'000;
  const fs::path dir = argc > 2 ? fs::path(argv[2]) : fs::temp_directory_path() / "mfcalib_bench_pcio";
  fs::create_directories(dir);
  mfcalib::PointCloud cloud;
  cloud.points.resize(n);
  cloud.intensity.resize(n);
  mfcalib::PointField& ring = cloud.addField("ring", mfcalib::FieldType::kU16);
  mfcalib::PointField& stamp = cloud.addField("timestamp", mfcalib::FieldType::kF64);
  for (std::size_t i = 0; i < n; ++i) {
    const float a = 1e-4f * static_cast<float>(i);
    cloud.points[i] = Eigen::Vector3f(20.0f * std::cos(a), 20.0f * std::sin(a), 0.001f * static_cast<float>(i % 1000));
    cloud.intensity[i] = static_cast<float>(i % 255);
    ring.values[i] = static_cast<double>(i % 64);
    stamp.values[i] = 1678066887.7 + 1e-8 * static_cast<double>(i);
  }
  std::printf("%zu points, fields x y z intensity ring(uint16) timestamp(float64)\n", n);
  struct Case {
    const char* name;
    const char* file;
    int kind;  // 0 binary, 1 binary_compressed, 2 ascii, 3 ply
  };
  const Case cases[] = {{"pcd binary", "bench.pcd", 0}, {"pcd binary_compressed", "bench_c.pcd", 1},
                        {"ply binary", "bench.ply", 3}, {"pcd ascii", "bench_a.pcd", 2}};
  for (const Case& c : cases) {
    const fs::path file = dir / c.file;
    auto t0 = std::chrono::steady_clock::now();
    double c0 = cpuSeconds();
    if (c.kind == 3) mfcalib::writePly(file, cloud);
    else
      mfcalib::writePcd(file, cloud,
                        c.kind == 0   ? mfcalib::PcdEncoding::kBinary
                        : c.kind == 1 ? mfcalib::PcdEncoding::kBinaryCompressed
                                      : mfcalib::PcdEncoding::kAscii);
    const double write_s = secondsSince(t0), write_cpu = cpuSeconds() - c0;
    t0 = std::chrono::steady_clock::now();
    c0 = cpuSeconds();
    mfcalib::PointCloudReadReport report;
    const mfcalib::PointCloud back = mfcalib::readPointCloud(file, &report);
    const double read_s = secondsSince(t0), read_cpu = cpuSeconds() - c0;
    const bool same = back.size() == n && back.points.back() == cloud.points.back() &&
                      back.field("timestamp")->values.back() == stamp.values.back();
    std::printf("%-22s write %6.2f s (cpu %5.2f)  read %6.2f s (cpu %5.2f)  %7.1f MB  %s\n", c.name, write_s,
                write_cpu, read_s, read_cpu,
                static_cast<double>(fs::file_size(file)) / 1e6, same ? "round trip ok" : "ROUND TRIP DIFFERS");
    fs::remove(file);
  }
  benchSimulatedLayout(n, dir);
  fs::remove_all(dir);
  return 0;
}
