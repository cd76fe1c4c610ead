// Point cloud files: exact round trips of every field type through PCD (ascii, binary,
// binary_compressed) and PLY, hand-made PLY and KITTI files, NaN dropping.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>

#include "mfcalib/core/error.hpp"
#include "mfcalib/core/point_cloud_io.hpp"

namespace mfcalib {
namespace {

namespace fs = std::filesystem;

class PointCloudIo : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("mfcalib_pcio_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path path(const std::string& name) const { return dir_ / name; }
  void writeBytes(const fs::path& p, const std::string& bytes) const {
    std::ofstream(p, std::ios::binary).write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  }
  fs::path dir_;
};

/// Every field type at its extremes, float values that are exactly float, doubles that are not.
PointCloud makeRichCloud(std::size_t n) {
  PointCloud c;
  for (std::size_t i = 0; i < n; ++i) {
    const float t = static_cast<float>(i);
    c.points.emplace_back(0.1f * t - 3.3f, std::sin(t) * 50.0f, 1e-3f * t * t);
    c.intensity.push_back(static_cast<float>(i % 256) + 0.25f);
  }
  auto add = [&](const char* name, FieldType type, auto value) {
    PointField& f = c.addField(name, type);
    for (std::size_t i = 0; i < n; ++i) f.values[i] = value(i);
  };
  add("ring", FieldType::kU16, [](std::size_t i) { return static_cast<double>(i % 64); });
  add("timestamp", FieldType::kF64, [](std::size_t i) { return 1678066887.7009459 + 1e-7 * i; });
  add("u8", FieldType::kU8, [](std::size_t i) { return i % 2 ? 255.0 : 0.0; });
  add("i8", FieldType::kI8, [](std::size_t i) { return i % 2 ? -128.0 : 127.0; });
  add("i16", FieldType::kI16, [](std::size_t i) { return i % 2 ? -32768.0 : 32767.0; });
  add("label", FieldType::kU32, [](std::size_t i) { return 4294967295.0 - static_cast<double>(i); });
  add("i32", FieldType::kI32, [](std::size_t i) { return -2147483648.0 + static_cast<double>(i); });
  add("f32", FieldType::kF32, [](std::size_t i) { return static_cast<double>(1.1f * static_cast<float>(i)); });
  add("u64", FieldType::kU64, [](std::size_t i) { return 9007199254740992.0 - static_cast<double>(i); });
  add("i64", FieldType::kI64, [](std::size_t i) { return -9007199254740992.0 + static_cast<double>(i); });
  return c;
}

void expectSameCloud(const PointCloud& a, const PointCloud& b, bool same_types = true) {
  ASSERT_EQ(a.size(), b.size());
  ASSERT_EQ(a.hasIntensity(), b.hasIntensity());
  for (std::size_t i = 0; i < a.size(); ++i) {
    ASSERT_EQ(a.points[i], b.points[i]) << "point " << i;
    if (a.hasIntensity()) {
      ASSERT_EQ(a.intensity[i], b.intensity[i]) << "point " << i;
    }
  }
  ASSERT_EQ(a.fields.size(), b.fields.size());
  for (std::size_t k = 0; k < a.fields.size(); ++k) {
    const PointField& fa = a.fields[k];
    const PointField* fb = b.field(fa.name);
    ASSERT_NE(fb, nullptr) << fa.name;
    if (same_types) {
      EXPECT_EQ(fa.type, fb->type) << fa.name;
    }
    for (std::size_t i = 0; i < a.size(); ++i) ASSERT_EQ(fa.values[i], fb->values[i]) << fa.name << " point " << i;
  }
}

TEST_F(PointCloudIo, PcdRoundTripsKeepValuesAndTypes) {
  const PointCloud cloud = makeRichCloud(777);
  const std::pair<PcdEncoding, const char*> encodings[] = {{PcdEncoding::kAscii, "pcd ascii"},
                                                           {PcdEncoding::kBinary, "pcd binary"},
                                                           {PcdEncoding::kBinaryCompressed, "pcd binary_compressed"}};
  for (const auto& [encoding, name] : encodings) {
    SCOPED_TRACE(name);
    const fs::path file = path("rich.pcd");
    writePcd(file, cloud, encoding);
    PointCloudReadReport report;
    const PointCloud back = readPointCloud(file, &report);
    EXPECT_EQ(report.format, name);
    EXPECT_EQ(report.points_in_file, 777u);
    EXPECT_EQ(report.dropped_non_finite, 0u);
    ASSERT_EQ(report.field_names.size(), 14u);
    EXPECT_EQ(report.field_names[3], "intensity");
    expectSameCloud(cloud, back);
  }
}

TEST_F(PointCloudIo, PlyRoundTripWithColour) {
  const PointCloud cloud = makeRichCloud(300);
  std::vector<std::array<std::uint8_t, 3>> rgb;
  for (std::size_t i = 0; i < cloud.size(); ++i)
    rgb.push_back({static_cast<std::uint8_t>(i), static_cast<std::uint8_t>(255 - i % 256), 7});
  const fs::path file = path("rich.ply");
  writePly(file, cloud, rgb);
  PointCloudReadReport report;
  const PointCloud back = readPointCloud(file, &report);
  EXPECT_EQ(report.format, "ply binary_little_endian");
  ASSERT_EQ(back.fields.size(), cloud.fields.size() + 3);
  // PLY has no 64-bit integers: they come back as float64 with the same values.
  EXPECT_EQ(back.field("u64")->type, FieldType::kF64);
  EXPECT_EQ(back.field("ring")->type, FieldType::kU16);
  EXPECT_EQ(back.field("i8")->type, FieldType::kI8);
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    ASSERT_EQ(back.field("red")->values[i], rgb[i][0]);
    ASSERT_EQ(back.field("green")->values[i], rgb[i][1]);
    ASSERT_EQ(back.field("blue")->values[i], rgb[i][2]);
  }
  PointCloud without_colour = back;
  without_colour.fields.resize(cloud.fields.size());
  expectSameCloud(cloud, without_colour, false);
  EXPECT_THROW(writePly(path("bad.ply"), cloud, {{1, 2, 3}}), Error);  // one colour for 300 points
}

// writePlyRows writes the file writePly writes for cloud.select(rows), across several of its
// blocks of 65,536 rows, with rows repeated and out of order, with and without colour.
TEST_F(PointCloudIo, PlyOfSomeRowsIsThePlyOfTheirSelection) {
  const PointCloud cloud = makeRichCloud(90000);
  std::vector<std::size_t> rows;
  for (std::size_t i = 0; i < 150000; ++i) rows.push_back((i * 7919) % cloud.size());
  std::vector<std::array<std::uint8_t, 3>> rgb;
  for (std::size_t i = 0; i < rows.size(); ++i)
    rgb.push_back({static_cast<std::uint8_t>(i), static_cast<std::uint8_t>(i >> 8), static_cast<std::uint8_t>(i >> 16)});
  auto bytes = [](const fs::path& f) {
    std::ifstream in(f, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  };
  for (const bool colour : {false, true}) {
    SCOPED_TRACE(colour ? "with colour" : "without colour");
    const std::vector<std::array<std::uint8_t, 3>> c = colour ? rgb : std::vector<std::array<std::uint8_t, 3>>{};
    writePly(path("selected.ply"), cloud.select(rows), c);
    writePlyRows(path("rows.ply"), cloud, rows, c);
    writePlyRows(path("rows32.ply"), cloud, std::vector<std::uint32_t>(rows.begin(), rows.end()), c);
    const std::string a = bytes(path("selected.ply")), b = bytes(path("rows.ply")), b32 = bytes(path("rows32.ply"));
    ASSERT_GT(a.size(), 150000u * 20);
    EXPECT_TRUE(a == b) << "the files differ";
    EXPECT_TRUE(a == b32) << "the files differ (32-bit rows)";
  }
  EXPECT_THROW(writePlyRows(path("bad.ply"), cloud, std::vector<std::size_t>{cloud.size()}), Error);  // a row past the end
  EXPECT_THROW(writePlyRows(path("bad.ply"), cloud, std::vector<std::uint32_t>{static_cast<std::uint32_t>(cloud.size())}),
               Error);
  EXPECT_THROW(writePlyRows(path("bad.ply"), cloud, rows, {{1, 2, 3}}), Error);  // one colour for many rows
  EXPECT_FALSE(fs::exists(path("bad.ply")));
}

TEST_F(PointCloudIo, HandMadeAsciiPlySkipsOtherElements) {
  const fs::path file = path("cc.ply");
  writeBytes(file,
             "ply\r\nformat ascii 1.0\r\ncomment from CloudCompare\r\n"
             "element camera 1\r\nproperty list uchar float view\r\n"
             "element vertex 3\r\nproperty float x\r\nproperty float y\r\nproperty float z\r\n"
             "property list uchar int tags\r\nproperty float scalar_Intensity\r\nproperty short nx\r\n"
             "element face 1\r\nproperty list uchar int vertex_indices\r\nend_header\r\n"
             "3 0.5 1.5 2.5\r\n"
             "1 2 3 2 7 8 0.25 -4\r\n4 5 6 0 0.5 12\r\n+7 nan 9 1 3 1e1 5\r\n3 0 1 2\r\n");
  PointCloudReadReport report;
  const PointCloud c = readPointCloud(file, &report);
  EXPECT_EQ(report.format, "ply ascii");
  EXPECT_EQ(report.points_in_file, 3u);
  EXPECT_EQ(report.dropped_non_finite, 1u);
  ASSERT_EQ(c.size(), 2u);
  EXPECT_EQ(c.points[0], Eigen::Vector3f(1, 2, 3));
  EXPECT_EQ(c.points[1], Eigen::Vector3f(4, 5, 6));
  EXPECT_EQ(c.intensity[0], 0.25f);
  ASSERT_EQ(c.fields.size(), 1u);  // the list property is not a field
  EXPECT_EQ(c.fields[0].name, "nx");
  EXPECT_EQ(c.fields[0].type, FieldType::kI16);
  EXPECT_EQ(c.fields[0].values[0], -4.0);
  EXPECT_EQ(c.fields[0].values[1], 12.0);
}

TEST_F(PointCloudIo, BigEndianPlyWithFaceBeforeVertices) {
  auto be = [](auto v) {
    std::string s(sizeof(v), '\0');
    std::memcpy(s.data(), &v, sizeof(v));
    return std::string(s.rbegin(), s.rend());
  };
  std::string body;
  body += be(std::uint8_t{3}) + be(std::int32_t{0}) + be(std::int32_t{1}) + be(std::int32_t{2});  // one face
  for (int i = 0; i < 4; ++i)
    body += be(1.5f * i) + be(-2.0f) + be(100.0f + i) + be(static_cast<std::uint16_t>(1000 + i)) + be(0.125 * i);
  const fs::path file = path("be.ply");
  writeBytes(file, "ply\nformat binary_big_endian 1.0\nelement face 1\nproperty list uchar int vertex_indices\n"
                   "element vertex 4\nproperty float x\nproperty float y\nproperty float z\n"
                   "property ushort reflectivity\nproperty double t\nend_header\n" + body);
  PointCloudReadReport report;
  const PointCloud c = readPointCloud(file, &report);
  EXPECT_EQ(report.format, "ply binary_big_endian");
  ASSERT_EQ(c.size(), 4u);
  EXPECT_EQ(c.points[3], Eigen::Vector3f(4.5f, -2.0f, 103.0f));
  EXPECT_EQ(c.intensity[2], 1002.0f);
  ASSERT_NE(c.field("t"), nullptr);
  EXPECT_EQ(c.field("t")->type, FieldType::kF64);
  EXPECT_EQ(c.field("t")->values[3], 0.375);
}

TEST_F(PointCloudIo, KittiBinRoundTripDropsNaN) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const std::vector<float> raw = {1, 2, 3, 0.5f, nan, 0, 0, 0.1f, -7.25f, 8, 9.5f, 0.9f};
  const fs::path file = path("000000.bin");
  writeBytes(file, std::string(reinterpret_cast<const char*>(raw.data()), raw.size() * sizeof(float)));
  PointCloudReadReport report;
  const PointCloud c = readPointCloud(file, &report);
  EXPECT_EQ(report.format, "kitti bin");
  EXPECT_EQ(report.points_in_file, 3u);
  EXPECT_EQ(report.dropped_non_finite, 1u);
  ASSERT_EQ(c.size(), 2u);
  EXPECT_EQ(c.points[1], Eigen::Vector3f(-7.25f, 8, 9.5f));
  EXPECT_EQ(c.intensity[1], 0.9f);
  EXPECT_TRUE(c.fields.empty());
}

TEST_F(PointCloudIo, OrganizedPcdWithNaNsIsCompacted) {
  // 4 x 3 organized cloud, as depth-camera-like LiDAR drivers write it: NaN where there is no return.
  std::string body;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (int i = 0; i < 12; ++i) {
    const float xyz[3] = {i % 3 == 0 ? nan : static_cast<float>(i), 1.0f, 2.0f};
    const std::uint8_t ring = static_cast<std::uint8_t>(i / 4);
    body.append(reinterpret_cast<const char*>(xyz), sizeof(xyz));
    body.append(reinterpret_cast<const char*>(&ring), 1);
  }
  const fs::path file = path("organized.pcd");
  writeBytes(file, "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z ring\nSIZE 4 4 4 1\nTYPE F F F U\nCOUNT 1 1 1 1\n"
                   "WIDTH 4\nHEIGHT 3\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 12\nDATA binary\n" + body);
  PointCloudReadReport report;
  const PointCloud c = readPointCloud(file, &report);
  EXPECT_EQ(report.points_in_file, 12u);
  EXPECT_EQ(report.dropped_non_finite, 4u);
  ASSERT_EQ(c.size(), 8u);
  EXPECT_FALSE(c.hasIntensity());
  EXPECT_EQ(c.points[0].x(), 1.0f);
  EXPECT_EQ(c.points[7].x(), 11.0f);
  EXPECT_EQ(c.field("ring")->type, FieldType::kU8);
  EXPECT_EQ(c.field("ring")->values[7], 2.0);
}

TEST_F(PointCloudIo, PcdCountAndPaddingFields) {
  // "_" is PCL's padding (skipped); a field with COUNT 2 becomes hist_0 and hist_1.
  std::string body;
  for (int i = 0; i < 3; ++i) {
    const float xyz[3] = {static_cast<float>(i), 0.5f, -1.0f};
    const std::int16_t hist[2] = {static_cast<std::int16_t>(-i), static_cast<std::int16_t>(100 + i)};
    body.append(reinterpret_cast<const char*>(xyz), sizeof(xyz));
    body.append(4, '\x7f');
    body.append(reinterpret_cast<const char*>(hist), sizeof(hist));
  }
  const fs::path file = path("count.pcd");
  writeBytes(file, "VERSION .7\r\nFIELDS x y z _ hist\r\nSIZE 4 4 4 1 2\r\nTYPE F F F U I\r\nCOUNT 1 1 1 4 2\r\n"
                   "WIDTH 3\r\nHEIGHT 1\r\nPOINTS 3\r\nDATA binary\r\n" + body);
  PointCloudReadReport report;
  const PointCloud c = readPointCloud(file, &report);
  ASSERT_EQ(c.size(), 3u);
  ASSERT_EQ(c.fields.size(), 2u);
  EXPECT_EQ(c.fields[0].name, "hist_0");
  EXPECT_EQ(c.fields[1].name, "hist_1");
  EXPECT_EQ(c.fields[1].type, FieldType::kI16);
  EXPECT_EQ(c.fields[0].values[2], -2.0);
  EXPECT_EQ(c.fields[1].values[2], 102.0);
  EXPECT_EQ(c.points[2], Eigen::Vector3f(2.0f, 0.5f, -1.0f));
  EXPECT_EQ(report.field_names, (std::vector<std::string>{"x", "y", "z", "_", "hist"}));
}

TEST_F(PointCloudIo, EmptyCloudRoundTrips) {
  PointCloud empty;
  empty.addField("ring", FieldType::kU16);
  for (PcdEncoding e : {PcdEncoding::kAscii, PcdEncoding::kBinary, PcdEncoding::kBinaryCompressed}) {
    writePcd(path("empty.pcd"), empty, e);
    const PointCloud back = readPointCloud(path("empty.pcd"));
    EXPECT_TRUE(back.empty());
    ASSERT_NE(back.field("ring"), nullptr);
  }
  writePly(path("empty.ply"), empty);
  EXPECT_TRUE(readPointCloud(path("empty.ply")).empty());
}

TEST_F(PointCloudIo, AsciiPcdNaNAndInfAreDropped) {
  const fs::path file = path("nan.pcd");
  writeBytes(file, "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z intensity t\nSIZE 4 4 4 4 8\nTYPE F F F F F\n"
                   "WIDTH 5\nHEIGHT 1\nPOINTS 5\nDATA ascii\n"
                   "1 2 3 4 0.1\nnan nan nan 0 0.2\n\n  -1.5e2\t+2 3 nan 0.3\n4 -inf 6 7 0.4\n8 9 10 11 nan\n");
  PointCloudReadReport report;
  const PointCloud c = readPointCloud(file, &report);
  EXPECT_EQ(report.points_in_file, 5u);
  EXPECT_EQ(report.dropped_non_finite, 3u);  // xyz NaN, intensity NaN, y -inf
  ASSERT_EQ(c.size(), 2u);
  EXPECT_EQ(c.points[0], Eigen::Vector3f(1, 2, 3));
  EXPECT_EQ(c.field("t")->values[0], 0.1);
  EXPECT_TRUE(std::isnan(c.field("t")->values[1]));  // a NaN field value alone keeps the point
  EXPECT_EQ(c.intensity[1], 11.0f);
}

TEST_F(PointCloudIo, WriterRefusesValuesThatDoNotFit) {
  PointCloud c = makeRichCloud(4);
  c.field("ring")->values[2] = 70000;  // uint16
  const fs::path file = path("nofit.pcd");
  try {
    writePcd(file, c);
    FAIL() << "expected mfcalib::Error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(file.string()), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("ring"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(file));  // atomic: nothing half-written
}

}  // namespace
}  // namespace mfcalib
