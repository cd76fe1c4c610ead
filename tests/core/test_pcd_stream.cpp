// PcdStreamWriter: a PCD written row block by row block is byte for byte the file writePcd writes
// for the same cloud, whether the expected count was right, had fewer digits or more (the header
// is then rewritten and the rows moved), and it reads back.
#include <gtest/gtest.h>

#include <cstring>

#include "mfcalib/core/atomic_file.hpp"
#include "mfcalib/core/pcd_stream.hpp"
#include "mfcalib/core/point_cloud_io.hpp"
#include "temp_dir_fixture.hpp"

namespace mfcalib {
namespace {

class PcdStream : public test::TempDirTest {
 protected:
  PcdStream() : TempDirTest("pcd_stream") {}
};

const std::vector<std::pair<std::string, FieldType>> kColumns = {
    {"x", FieldType::kF32}, {"y", FieldType::kF32},   {"z", FieldType::kF32},
    {"intensity", FieldType::kF32}, {"label", FieldType::kU8}, {"time", FieldType::kF64}};

PointCloud cloudOf(std::size_t n) {
  PointCloud c;
  for (std::size_t i = 0; i < n; ++i) {
    c.points.emplace_back(0.5f * static_cast<float>(i), -1.25f, 1e-3f * static_cast<float>(i * i));
    c.intensity.push_back(static_cast<float>(i % 151));
  }
  PointField& label = c.addField("label", FieldType::kU8);
  PointField& time = c.addField("time", FieldType::kF64);
  for (std::size_t i = 0; i < n; ++i) {
    label.values[i] = static_cast<double>(i % 4);
    time.values[i] = 1.0 / 3.0 + 1e-6 * static_cast<double>(i);
  }
  return c;
}

/// Packed rows of points [begin, end) of `c` in kColumns' order.
std::vector<unsigned char> rows(const PointCloud& c, std::size_t begin, std::size_t end) {
  std::vector<unsigned char> out;
  auto put = [&](const void* p, std::size_t size) {
    const auto* b = static_cast<const unsigned char*>(p);
    out.insert(out.end(), b, b + size);
  };
  for (std::size_t i = begin; i < end; ++i) {
    put(c.points[i].data(), 12);
    put(&c.intensity[i], 4);
    const auto label = static_cast<std::uint8_t>(c.fields[0].values[i]);
    put(&label, 1);
    put(&c.fields[1].values[i], 8);
  }
  return out;
}

TEST_F(PcdStream, WritesTheBytesOfWritePcdWhateverTheExpectedCount) {
  for (const std::size_t n : {1u, 7u, 1000u, 12345u}) {
    const PointCloud cloud = cloudOf(n);
    const auto reference = dir_ / ("reference_" + std::to_string(n) + ".pcd");
    writePcd(reference, cloud, PcdEncoding::kBinary);
    const std::string expected = readText(reference);
    // Right, fewer digits (the rows move towards the end), more digits (towards the start).
    for (const std::size_t guess : {n, std::size_t{3}, std::size_t{123456789}}) {
      const auto file = dir_ / ("stream_" + std::to_string(n) + "_" + std::to_string(guess) + ".pcd");
      PcdStreamWriter w(file, kColumns, guess);
      EXPECT_EQ(w.pointStep(), 25u);
      for (std::size_t b = 0; b < n; b += 1000) {
        const std::size_t e = std::min(n, b + 1000);
        const std::vector<unsigned char> r = rows(cloud, b, e);
        w.append(r.data(), e - b);
      }
      w.finish();
      EXPECT_TRUE(readText(file) == expected) << n << " points, expected " << guess;
      const PointCloud back = readPointCloud(file);
      ASSERT_EQ(back.size(), n);
      EXPECT_EQ(back.field("time")->values[n - 1], cloud.fields[1].values[n - 1]);
    }
  }
}

TEST_F(PcdStream, RefusesColumnsThatDoNotStartWithXyzAndAppendsAfterFinish) {
  EXPECT_THROW(PcdStreamWriter(dir_ / "a.pcd", {{"y", FieldType::kF32}, {"x", FieldType::kF32}, {"z", FieldType::kF32}}, 1),
               Error);
  PcdStreamWriter w(dir_ / "b.pcd", kColumns, 1);
  w.finish();
  const unsigned char row[25] = {};
  EXPECT_THROW(w.append(row, 1), Error);
  EXPECT_THROW(PcdStreamWriter(dir_ / "missing" / "c.pcd", kColumns, 1), Error);
}

}  // namespace
}  // namespace mfcalib
