#include "arrays.hpp"

#include <pybind11/stl.h>

#include <cstring>

#include "mfcalib/core/error.hpp"

namespace mfcalib::py_binding {

namespace {

const char* numpyFormat(FieldType t) {
  switch (t) {
    case FieldType::kU8: return "u1";
    case FieldType::kU16: return "<u2";
    case FieldType::kU32: return "<u4";
    case FieldType::kI8: return "i1";
    case FieldType::kI16: return "<i2";
    case FieldType::kI32: return "<i4";
    case FieldType::kF32: return "<f4";
    case FieldType::kF64: return "<f8";
    case FieldType::kI64: return "<i8";
    default: return "<u8";
  }
}

template <class T>
void put(char* p, double v) {
  const T x = static_cast<T>(v);
  std::memcpy(p, &x, sizeof(T));
}

void putValue(char* p, FieldType t, double v) {
  switch (t) {
    case FieldType::kU8: put<std::uint8_t>(p, v); break;
    case FieldType::kU16: put<std::uint16_t>(p, v); break;
    case FieldType::kU32: put<std::uint32_t>(p, v); break;
    case FieldType::kI8: put<std::int8_t>(p, v); break;
    case FieldType::kI16: put<std::int16_t>(p, v); break;
    case FieldType::kI32: put<std::int32_t>(p, v); break;
    case FieldType::kF32: put<float>(p, v); break;
    case FieldType::kF64: put<double>(p, v); break;
    case FieldType::kI64: put<std::int64_t>(p, v); break;
    default: put<std::uint64_t>(p, v); break;
  }
}

}  // namespace

py::array cloudToNumpy(const PointCloud& c) {
  py::list names, formats, offsets;
  std::size_t size = 0;
  const auto add = [&](const std::string& name, FieldType t) {
    names.append(name);
    formats.append(numpyFormat(t));
    offsets.append(size);
    const std::size_t at = size;
    size += static_cast<std::size_t>(fieldTypeSize(t));
    return at;
  };
  const std::size_t ox = add("x", FieldType::kF32), oy = add("y", FieldType::kF32), oz = add("z", FieldType::kF32);
  const std::size_t oi = c.hasIntensity() ? add("intensity", FieldType::kF32) : 0;
  std::vector<std::size_t> of;
  for (const auto& f : c.fields) of.push_back(add(f.name, f.type));
  py::dict spec;
  spec["names"] = names;
  spec["formats"] = formats;
  spec["offsets"] = offsets;
  spec["itemsize"] = size;
  const std::vector<py::ssize_t> shape{static_cast<py::ssize_t>(c.size())};
  py::array out(py::dtype::from_args(spec), shape);
  char* base = static_cast<char*>(out.mutable_data());
  for (std::size_t i = 0; i < c.size(); ++i) {
    char* p = base + i * size;
    std::memcpy(p + ox, &c.points[i].x(), 4);
    std::memcpy(p + oy, &c.points[i].y(), 4);
    std::memcpy(p + oz, &c.points[i].z(), 4);
    if (c.hasIntensity()) std::memcpy(p + oi, &c.intensity[i], 4);
    for (std::size_t k = 0; k < c.fields.size(); ++k) putValue(p + of[k], c.fields[k].type, c.fields[k].values[i]);
  }
  return out;
}

PointCloud cloudFromNumpy(const py::array& a) {
  const py::object fields = a.dtype().attr("fields");
  if (fields.is_none()) throw Error("a point cloud must be a structured array with fields x, y, z");
  const py::dict f = fields;
  for (const char* n : {"x", "y", "z"})
    if (!f.contains(n)) throw Error(std::string("a point cloud needs the field '") + n + "'");
  const auto column = [&](const char* name) {
    const py::array col = py::array_t<double, py::array::c_style | py::array::forcecast>(a[py::str(name)]);
    const double* d = static_cast<const double*>(col.data());
    return std::vector<double>(d, d + col.size());
  };
  PointCloud c;
  const auto x = column("x"), y = column("y"), z = column("z");
  for (std::size_t i = 0; i < x.size(); ++i)
    c.points.emplace_back(static_cast<float>(x[i]), static_cast<float>(y[i]), static_cast<float>(z[i]));
  if (f.contains("intensity"))
    for (double v : column("intensity")) c.intensity.push_back(static_cast<float>(v));
  for (const auto& item : f) {
    const std::string name = py::str(item.first);
    if (name == "x" || name == "y" || name == "z" || name == "intensity") continue;
    const py::dtype dt = py::reinterpret_borrow<py::tuple>(item.second)[0].cast<py::dtype>();
    const char kind = dt.kind();
    const std::size_t bytes = static_cast<std::size_t>(dt.itemsize());
    FieldType t = FieldType::kF64;
    if (kind == 'f') t = bytes == 4 ? FieldType::kF32 : FieldType::kF64;
    else if (kind == 'u') t = bytes == 1 ? FieldType::kU8 : bytes == 2 ? FieldType::kU16 : bytes == 4 ? FieldType::kU32 : FieldType::kU64;
    else if (kind == 'i') t = bytes == 1 ? FieldType::kI8 : bytes == 2 ? FieldType::kI16 : bytes == 4 ? FieldType::kI32 : FieldType::kI64;
    else throw Error("point field '" + name + "' is not numeric");
    PointField& pf = c.addField(name, t);
    pf.values = column(name.c_str());
  }
  return c;
}

py::array imageToNumpy(const Image8& img) {
  std::vector<py::ssize_t> shape{img.height, img.width};
  if (img.channels > 1) shape.push_back(img.channels);
  py::array_t<std::uint8_t> out(shape);
  std::memcpy(out.mutable_data(), img.data.data(), img.data.size());
  return std::move(out);
}

py::array_t<double> poseToNumpy(const Isometry3d& T) {
  py::array_t<double> out({4, 4});
  auto m = out.mutable_unchecked<2>();
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) m(r, c) = T.matrix()(r, c);
  return out;
}

Isometry3d poseFromNumpy(const py::array_t<double>& a) {
  if (a.ndim() != 2 || a.shape(0) != 4 || a.shape(1) != 4) throw Error("a pose must be a 4x4 array");
  const auto m = a.unchecked<2>();
  Isometry3d T = Isometry3d::Identity();
  Eigen::Matrix3d R;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) R(r, c) = m(r, c);
    T.translation()(r) = m(r, 3);
  }
  if ((R * R.transpose() - Eigen::Matrix3d::Identity()).norm() > 1e-6 || R.determinant() <= 0)
    throw Error("a pose's 3x3 part must be a rotation");
  T.linear() = R;
  return T;
}

py::dict cameraToDict(const CameraModel& c) {
  py::dict d;
  d["model"] = distortionModelName(c.model);
  d["width"] = c.width;
  d["height"] = c.height;
  d["fx"] = c.fx;
  d["fy"] = c.fy;
  d["cx"] = c.cx;
  d["cy"] = c.cy;
  d["distortion"] = c.distortion;
  return d;
}

}  // namespace mfcalib::py_binding
