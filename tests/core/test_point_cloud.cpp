// The point cloud container: fields, selection, appending, dropping non-finite points.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "mfcalib/core/error.hpp"
#include "mfcalib/core/point_cloud.hpp"

namespace mfcalib {
namespace {

PointCloud makeCloud(std::size_t n, bool with_intensity) {
  PointCloud c;
  for (std::size_t i = 0; i < n; ++i) {
    c.points.emplace_back(static_cast<float>(i), 2.0f * static_cast<float>(i), -static_cast<float>(i));
    if (with_intensity) c.intensity.push_back(10.0f + static_cast<float>(i));
  }
  PointField& ring = c.addField("ring", FieldType::kU16);
  for (std::size_t i = 0; i < n; ++i) ring.values[i] = static_cast<double>(i % 4);
  c.addField("time", FieldType::kF64, 0.5);
  return c;
}

TEST(FieldType, NamesAndSizes) {
  const std::pair<FieldType, int> sizes[] = {{FieldType::kU8, 1},  {FieldType::kI8, 1},  {FieldType::kU16, 2},
                                             {FieldType::kI16, 2}, {FieldType::kU32, 4}, {FieldType::kI32, 4},
                                             {FieldType::kF32, 4}, {FieldType::kF64, 8}, {FieldType::kU64, 8},
                                             {FieldType::kI64, 8}};
  for (const auto& [t, s] : sizes) EXPECT_EQ(fieldTypeSize(t), s) << fieldTypeName(t);
  EXPECT_EQ(fieldTypeName(FieldType::kU16), "uint16");
  EXPECT_EQ(fieldTypeName(FieldType::kF64), "float64");
  EXPECT_TRUE(fieldTypeIsInteger(FieldType::kI32));
  EXPECT_FALSE(fieldTypeIsInteger(FieldType::kF32));
}

TEST(FieldType, ValueFits) {
  EXPECT_TRUE(fieldValueFits(FieldType::kU8, 255));
  EXPECT_FALSE(fieldValueFits(FieldType::kU8, 256));
  EXPECT_FALSE(fieldValueFits(FieldType::kU8, -1));
  EXPECT_FALSE(fieldValueFits(FieldType::kU16, 1.5));
  EXPECT_TRUE(fieldValueFits(FieldType::kI16, -32768));
  EXPECT_FALSE(fieldValueFits(FieldType::kI16, 32768));
  EXPECT_TRUE(fieldValueFits(FieldType::kU32, 4294967295.0));
  EXPECT_FALSE(fieldValueFits(FieldType::kI32, 2147483648.0));
  EXPECT_FALSE(fieldValueFits(FieldType::kU32, std::nan("")));
  EXPECT_TRUE(fieldValueFits(FieldType::kF32, std::nan("")));
  EXPECT_TRUE(fieldValueFits(FieldType::kF64, 1e300));
}

TEST(PointCloud, AddFieldFillsAndReturnsExisting) {
  PointCloud c = makeCloud(5, true);
  PointField& f = c.addField("label", FieldType::kU32, 7.0);
  EXPECT_EQ(f.values.size(), 5u);
  EXPECT_EQ(f.values[3], 7.0);
  f.values[3] = 9.0;
  PointField& again = c.addField("label", FieldType::kU8, 1.0);
  EXPECT_EQ(again.values[3], 9.0);
  EXPECT_EQ(again.type, FieldType::kU32);
  EXPECT_EQ(c.fields.size(), 3u);
  ASSERT_NE(c.field("ring"), nullptr);
  EXPECT_EQ(c.field("nope"), nullptr);
  EXPECT_NO_THROW(c.checkConsistent());
}

TEST(PointCloud, SelectKeepsEveryField) {
  const PointCloud c = makeCloud(10, true);
  const PointCloud s = c.select({7, 2, 2});
  ASSERT_EQ(s.size(), 3u);
  EXPECT_EQ(s.points[0], c.points[7]);
  EXPECT_EQ(s.points[2], c.points[2]);
  EXPECT_EQ(s.intensity[0], 17.0f);
  EXPECT_EQ(s.field("ring")->values[0], 3.0);
  EXPECT_EQ(s.field("ring")->type, FieldType::kU16);
  EXPECT_EQ(s.field("time")->values[1], 0.5);
  EXPECT_THROW(c.select({10}), Error);
}

TEST(PointCloud, AppendChecksLayout) {
  PointCloud a = makeCloud(3, true);
  a.append(makeCloud(4, true));
  ASSERT_EQ(a.size(), 7u);
  EXPECT_EQ(a.points[6], Eigen::Vector3f(3, 6, -3));
  EXPECT_EQ(a.intensity[6], 13.0f);
  EXPECT_EQ(a.field("ring")->values[6], 3.0);
  EXPECT_NO_THROW(a.checkConsistent());

  EXPECT_THROW(a.append(makeCloud(2, false)), Error);  // intensity on one side only
  PointCloud other = makeCloud(2, true);
  other.fields[1].name = "timestamp";
  EXPECT_THROW(a.append(other), Error);

  PointCloud empty;  // no layout yet: takes the other's
  empty.append(makeCloud(2, true));
  EXPECT_EQ(empty.size(), 2u);
  EXPECT_EQ(empty.fields.size(), 2u);
}

TEST(PointCloud, RemoveNonFiniteCompactsAllFields) {
  PointCloud c = makeCloud(6, true);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float inf = std::numeric_limits<float>::infinity();
  c.points[1].y() = nan;
  c.points[3].z() = -inf;
  c.intensity[4] = nan;
  EXPECT_EQ(c.removeNonFinite(), 3u);
  ASSERT_EQ(c.size(), 3u);
  EXPECT_EQ(c.points[0].x(), 0.0f);
  EXPECT_EQ(c.points[1].x(), 2.0f);
  EXPECT_EQ(c.points[2].x(), 5.0f);
  EXPECT_EQ(c.intensity[2], 15.0f);
  EXPECT_EQ(c.field("ring")->values[2], 1.0);
  EXPECT_EQ(c.field("time")->values.size(), 3u);
  EXPECT_EQ(c.removeNonFinite(), 0u);
}

// The first point to drop is searched for in parallel blocks: points to drop in several blocks,
// the first far from the start, must leave the kept points in their order with their values.
TEST(PointCloud, RemoveNonFiniteAcrossManyBlocks) {
  const std::size_t n = 400000;
  PointCloud c = makeCloud(n, true);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const std::vector<std::size_t> bad = {130001, 130002, 200000, 262143, 399999};
  for (std::size_t k = 0; k < bad.size(); ++k) {
    if (k % 2 == 0) c.points[bad[k]].x() = nan;
    else c.intensity[bad[k]] = std::numeric_limits<float>::infinity();
  }
  EXPECT_EQ(c.removeNonFinite(), bad.size());
  ASSERT_EQ(c.size(), n - bad.size());
  ASSERT_EQ(c.intensity.size(), c.size());
  std::size_t j = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (std::find(bad.begin(), bad.end(), i) != bad.end()) continue;
    ASSERT_EQ(c.points[j].x(), static_cast<float>(i)) << "kept point " << j;
    ASSERT_EQ(c.intensity[j], 10.0f + static_cast<float>(i));
    ASSERT_EQ(c.field("ring")->values[j], static_cast<double>(i % 4));
    ++j;
  }
  EXPECT_EQ(c.removeNonFinite(), 0u);
  EXPECT_EQ(c.size(), n - bad.size());
}

TEST(PointCloud, CheckConsistentCatchesSizeMismatch) {
  PointCloud c = makeCloud(4, true);
  c.intensity.pop_back();
  EXPECT_THROW(c.checkConsistent(), Error);
  c = makeCloud(4, false);
  c.fields[0].values.push_back(1.0);
  EXPECT_THROW(c.checkConsistent(), Error);
  c = makeCloud(4, false);
  c.fields[1].name = "ring";
  EXPECT_THROW(c.checkConsistent(), Error);
}

}  // namespace
}  // namespace mfcalib
