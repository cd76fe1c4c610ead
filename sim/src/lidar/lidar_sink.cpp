// The LiDAR's point sinks (lidar_sink.hpp).
#include "mfcalib/sim/lidar_sink.hpp"

#include <cstring>

#include "mfcalib/core/error.hpp"

namespace mfcalib::sim {
namespace {

constexpr std::size_t kExtra = 12;  // columns after x y z intensity

/// Appends a value as `T`'s little-endian bytes (the machine's order: x86 and ARM are both little-endian).
template <class T>
unsigned char* put(unsigned char* d, T v) {
  std::memcpy(d, &v, sizeof(T));
  return d + sizeof(T);
}

}  // namespace

const std::vector<std::pair<std::string, FieldType>>& lidarCloudColumns() {
  static const std::vector<std::pair<std::string, FieldType>> columns = {
      {"x", FieldType::kF32},      {"y", FieldType::kF32},      {"z", FieldType::kF32},
      {"intensity", FieldType::kF32}, {"label", FieldType::kU8}, {"x0", FieldType::kF32},
      {"y0", FieldType::kF32},     {"z0", FieldType::kF32},     {"xs", FieldType::kF32},
      {"ys", FieldType::kF32},     {"zs", FieldType::kF32},     {"object", FieldType::kU32},
      {"echoes", FieldType::kU8},  {"return_index", FieldType::kU8}, {"channel", FieldType::kU8},
      {"time", FieldType::kF64}};
  return columns;
}

CloudSink::CloudSink() {
  const auto& cols = lidarCloudColumns();
  for (std::size_t f = 4; f < cols.size(); ++f) cloud_.addField(cols[f].first, cols[f].second);
  for (PointField& f : cloud_.fields) columns_.push_back(&f);
}

void CloudSink::consume(const LidarPoint* points, std::size_t count) {
  const std::size_t n0 = cloud_.size(), n = n0 + count;
  cloud_.points.resize(n);
  cloud_.intensity.resize(n);
  for (PointField* f : columns_) f->values.resize(n);
  double* col[kExtra];
  for (std::size_t f = 0; f < kExtra; ++f) col[f] = columns_[f]->values.data() + n0;
  for (std::size_t k = 0; k < count; ++k) {
    const LidarPoint& p = points[k];
    cloud_.points[n0 + k] = p.p;
    cloud_.intensity[n0 + k] = p.intensity;
    const double v[kExtra] = {double(p.label), p.p0.x(), p.p0.y(), p.p0.z(), p.ps.x(), p.ps.y(), p.ps.z(),
                              double(p.object), double(p.echoes), double(p.return_index), double(p.channel), p.time};
    for (std::size_t f = 0; f < kExtra; ++f) col[f][k] = v[f];
  }
}

PointCloud CloudSink::take() {
  PointCloud out = std::move(cloud_);
  cloud_ = PointCloud{};
  columns_.clear();
  const auto& cols = lidarCloudColumns();
  for (std::size_t f = 4; f < cols.size(); ++f) cloud_.addField(cols[f].first, cols[f].second);
  for (PointField& f : cloud_.fields) columns_.push_back(&f);
  return out;
}

PcdSink::PcdSink(const std::filesystem::path& path, std::size_t expected_points, const std::filesystem::path& name,
                 bool keep_top_view)
    : writer_(path, lidarCloudColumns(), expected_points, name), keep_top_view_(keep_top_view) {
  if (keep_top_view_) {
    xyz_.reserve(expected_points);
    labels_.reserve(expected_points);
  }
}

void PcdSink::consume(const LidarPoint* points, std::size_t count) {
  const std::size_t step = writer_.pointStep();
  rows_.resize(count * step);
  unsigned char* d = rows_.data();
  for (std::size_t k = 0; k < count; ++k) {
    const LidarPoint& p = points[k];
    d = put(d, p.p.x());
    d = put(d, p.p.y());
    d = put(d, p.p.z());
    d = put(d, p.intensity);
    d = put(d, p.label);
    d = put(d, p.p0.x());
    d = put(d, p.p0.y());
    d = put(d, p.p0.z());
    d = put(d, p.ps.x());
    d = put(d, p.ps.y());
    d = put(d, p.ps.z());
    d = put(d, p.object);
    d = put(d, p.echoes);
    d = put(d, p.return_index);
    d = put(d, p.channel);
    d = put(d, p.time);
  }
  writer_.append(rows_.data(), count);
  if (keep_top_view_) {
    for (std::size_t k = 0; k < count; ++k) {
      xyz_.push_back(points[k].p);
      labels_.push_back(points[k].label);
    }
  }
}

void PcdSink::finish() { writer_.finish(); }

}  // namespace mfcalib::sim
