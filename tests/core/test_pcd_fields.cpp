// PointCloudReadOptions::fields (load only some fields) in every reader, and through
// CaptureLoadOptions::cloud_fields: the kept columns hold exactly what a full read gives, the
// others are absent, the report still lists the file's fields.
#include <gtest/gtest.h>

#include <cmath>

#include "core/capture_fixture.hpp"
#include "mfcalib/core/error.hpp"
#include "mfcalib/core/point_cloud_io.hpp"

namespace mfcalib {
namespace {

namespace fs = std::filesystem;
using Fields = std::vector<std::string>;

class PcdFields : public test::CaptureTest {};

PointCloud simulatedLikeCloud(std::size_t n) {
  PointCloud c;
  PointField label{"label", FieldType::kU8, {}}, x0{"x0", FieldType::kF32, {}}, ring{"ring", FieldType::kU16, {}},
      time{"time", FieldType::kF64, {}};
  for (std::size_t i = 0; i < n; ++i) {
    const float t = static_cast<float>(i);
    c.points.emplace_back(10.0f + 0.01f * t, std::sin(t), std::cos(t));
    c.intensity.push_back(static_cast<float>(i % 200) + 0.5f);
    label.values.push_back(static_cast<double>(i % 7));
    x0.values.push_back(static_cast<double>(0.5f * t));
    ring.values.push_back(static_cast<double>(i % 6));
    time.values.push_back(1e-6 * static_cast<double>(i) + 1700000000.0);
  }
  c.fields = {label, x0, ring, time};
  return c;
}

PointCloud readWith(const fs::path& file, const Fields& fields, PointCloudReadReport* report = nullptr) {
  PointCloudReadOptions o;
  o.fields = fields;
  return readPointCloud(file, o, report);
}

void expectSubsetOf(const PointCloud& sub, const PointCloud& full, const Fields& kept, bool intensity) {
  ASSERT_EQ(sub.size(), full.size());
  EXPECT_EQ(sub.points, full.points);
  EXPECT_EQ(sub.hasIntensity(), intensity);
  if (intensity) {
    EXPECT_EQ(sub.intensity, full.intensity);
  }
  ASSERT_EQ(sub.fields.size(), kept.size());
  for (std::size_t k = 0; k < kept.size(); ++k) {
    EXPECT_EQ(sub.fields[k].name, kept[k]);
    ASSERT_NE(full.field(kept[k]), nullptr) << kept[k];
    EXPECT_EQ(sub.fields[k].type, full.field(kept[k])->type);
    EXPECT_EQ(sub.fields[k].values, full.field(kept[k])->values) << kept[k];
  }
}

TEST_F(PcdFields, EveryFormatKeepsOnlyTheAskedFields) {
  const PointCloud cloud = simulatedLikeCloud(3000);
  struct Case {
    const char* file;
    int kind;  // 0..2 PCD encodings, 3 PLY
  } cases[] = {{"b.pcd", 0}, {"c.pcd", 1}, {"a.pcd", 2}, {"b.ply", 3}};
  for (const Case& c : cases) {
    SCOPED_TRACE(c.file);
    const fs::path file = dir_ / c.file;
    if (c.kind == 3) writePly(file, cloud);
    else writePcd(file, cloud, c.kind == 0 ? PcdEncoding::kBinary : c.kind == 1 ? PcdEncoding::kBinaryCompressed : PcdEncoding::kAscii);
    const PointCloud full = readPointCloud(file);
    PointCloudReadReport report;
    expectSubsetOf(readWith(file, {"intensity", "ring"}, &report), full, {"ring"}, true);
    EXPECT_EQ(report.field_names.size(), 8u);  // the file's: x y z intensity label x0 ring time
    expectSubsetOf(readWith(file, {"time", "label", "not_there"}), full, {"label", "time"}, false);
    expectSubsetOf(readWith(file, {}), full, {}, false);
    expectSubsetOf(readWith(file, {"x", "y"}), full, {}, false);
  }
}

TEST_F(PcdFields, KittiBin) {
  const float rec[2][4] = {{1, 2, 3, 0.5f}, {4, 5, 6, 0.25f}};
  const fs::path file = dir_ / "scan.bin";
  std::ofstream(file, std::ios::binary).write(reinterpret_cast<const char*>(rec), sizeof(rec));
  EXPECT_TRUE(readWith(file, {"intensity"}).hasIntensity());
  const PointCloud xyz = readWith(file, {});
  ASSERT_EQ(xyz.size(), 2u);
  EXPECT_FALSE(xyz.hasIntensity());
  EXPECT_EQ(xyz.points[1], Eigen::Vector3f(4, 5, 6));
}

TEST_F(PcdFields, IntensityByItsOwnNameOrByTheWordIntensity) {
  const fs::path file = write("refl.pcd",
                              "VERSION 0.7\nFIELDS x y z reflectivity ring\nSIZE 4 4 4 4 2\nTYPE F F F F U\n"
                              "WIDTH 2\nPOINTS 2\nDATA ascii\n1 2 3 7 1\n4 5 6 9 2\n");
  for (const Fields& f : {Fields{"intensity"}, Fields{"reflectivity"}}) {
    const PointCloud c = readWith(file, f);
    ASSERT_TRUE(c.hasIntensity());
    EXPECT_EQ(c.intensity[1], 9.0f);
    EXPECT_TRUE(c.fields.empty());
  }
}

TEST_F(PcdFields, CountFieldsByWholeNameOrElement) {
  const fs::path file = write("hist.pcd",
                              "VERSION 0.7\nFIELDS x y z hist\nSIZE 4 4 4 2\nTYPE F F F I\nCOUNT 1 1 1 3\n"
                              "WIDTH 1\nPOINTS 1\nDATA ascii\n1 2 3 -1 -2 -3\n");
  const PointCloud whole = readWith(file, {"hist"});
  ASSERT_EQ(whole.fields.size(), 3u);
  EXPECT_EQ(whole.field("hist_2")->values[0], -3.0);
  const PointCloud one = readWith(file, {"hist_1"});
  ASSERT_EQ(one.fields.size(), 1u);
  EXPECT_EQ(one.fields[0].name, "hist_1");
  EXPECT_EQ(one.fields[0].values[0], -2.0);
}

TEST_F(PcdFields, NanIntensityDropsAPointOnlyWhenIntensityIsLoaded) {
  const fs::path file = write("nan_i.pcd",
                              "VERSION 0.7\nFIELDS x y z intensity\nSIZE 4 4 4 4\nTYPE F F F F\n"
                              "WIDTH 3\nPOINTS 3\nDATA ascii\n1 2 3 7\n4 5 6 nan\nnan 0 0 1\n");
  PointCloudReadReport report;
  EXPECT_EQ(readWith(file, {"intensity"}, &report).size(), 1u);
  EXPECT_EQ(report.dropped_non_finite, 2u);
  EXPECT_EQ(readWith(file, {}, &report).size(), 2u);
  EXPECT_EQ(report.dropped_non_finite, 1u);
}

TEST_F(PcdFields, EmptyNameIsRefused) {
  const fs::path file = write("one.pcd", "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 1\nPOINTS 1\nDATA ascii\n1 2 3\n");
  EXPECT_THROW(readWith(file, {"intensity", ""}), Error);
  EXPECT_EQ(readWith(file, {"intensity"}).size(), 1u);
}

TEST_F(PcdFields, CaptureLoadOptionsPassTheSubset) {
  writeSmallCapture();
  writePcd(dir_ / "cloud.pcd", simulatedLikeCloud(500));
  CaptureLoadOptions options;
  options.cloud_fields = Fields{"intensity", "ring"};
  const Capture c = loadCapture(smallManifest(), options);
  const Capture full = loadCapture(smallManifest());
  expectSubsetOf(c.cloud, full.cloud, {"ring"}, true);
  EXPECT_EQ(c.cloud_fields, full.cloud_fields);
  EXPECT_EQ(c.cloud_fields.size(), 8u);
  ASSERT_EQ(c.extrinsic_views.size(), full.extrinsic_views.size());
  EXPECT_EQ(c.extrinsic_views[0].points_in_image, full.extrinsic_views[0].points_in_image);
}

}  // namespace
}  // namespace mfcalib
