#pragma once
// The point cloud container shared by the simulator and the calibrator: xyz, an optional
// intensity, and any number of named per-point fields (ring, time, label, object id, ...).
// Field values are stored as double for simplicity and exactness (uint32 ids, float64 times);
// the declared type is what the writers put in the file.
#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace mfcalib {

/// kI64/kU64 exist so that PCD files with 64-bit integer fields (e.g. uint64 nanosecond stamps) keep
/// their declared type; their values are held as double, so they are exact only up to 2^53.
enum class FieldType { kU8, kU16, kU32, kI8, kI16, kI32, kF32, kF64, kI64, kU64 };
std::string fieldTypeName(FieldType t);  ///< "uint8", ..., "float64", "int64", "uint64"
int fieldTypeSize(FieldType t);          ///< bytes
bool fieldTypeIsInteger(FieldType t);
/// True when `v` is exactly representable in `t` (integral and in range for the integer types;
/// any value, NaN included, for the float types). The writers refuse values that are not.
bool fieldValueFits(FieldType t, double v);

struct PointField {
  std::string name;
  FieldType type = FieldType::kF32;
  std::vector<double> values;  ///< one per point
};

class PointCloud {
 public:
  std::vector<Eigen::Vector3f> points;  ///< metres, sensor frame
  std::vector<float> intensity;         ///< empty when the cloud has no intensity; else one per point
  std::vector<PointField> fields;       ///< extra per-point fields, each sized like points

  std::size_t size() const { return points.size(); }
  bool empty() const { return points.empty(); }
  bool hasIntensity() const { return !intensity.empty(); }

  /// The field of that name, or nullptr.
  const PointField* field(const std::string& name) const;
  PointField* field(const std::string& name);
  /// Adds (or returns the existing) field, sized to the cloud and filled with `fill`.
  PointField& addField(const std::string& name, FieldType type, double fill = 0.0);

  void reserve(std::size_t n);
  /// The points at `indices`, with all their fields.
  PointCloud select(const std::vector<std::size_t>& indices) const;
  /// Appends another cloud with the same field names (throws mfcalib::Error otherwise).
  void append(const PointCloud& other);

  /// Drops points whose xyz (or intensity) is NaN/Inf; returns how many were dropped.
  std::size_t removeNonFinite();
  /// Throws mfcalib::Error when field sizes disagree with the number of points.
  void checkConsistent() const;
};

}  // namespace mfcalib
