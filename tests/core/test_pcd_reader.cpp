// Our binary and binary_compressed PCD reader: hand-made files of every PCD type with COUNT > 1,
// bodies larger than one read chunk, truncated bodies, and PCL's reading of the same files as the
// reference (readPcdWithPcl). The compressed files are made here with a literal-only LZF stream,
// so the decoder is checked against an encoder that is not ours.
#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>
#include <random>

#include "core/temp_dir_fixture.hpp"
#include "mfcalib/core/point_cloud_io.hpp"

namespace mfcalib {
namespace {

namespace fs = std::filesystem;

class PcdReader : public test::TempDirTest {
 protected:
  PcdReader() : TempDirTest("pcd_reader") {}
  fs::path writeBytes(const std::string& name, const std::string& bytes) {
    const fs::path p = dir_ / name;
    std::ofstream(p, std::ios::binary).write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    return p;
  }
};

/// One field of a hand-made file: PCD type letter and size, COUNT, and the value of element k of
/// point i (chosen to fit the type exactly).
struct HandField {
  std::string name;
  char type;
  int size;
  int count;
};

const std::vector<HandField> kFields = {
    {"x", 'F', 4, 1},   {"y", 'F', 4, 1},   {"z", 'F', 4, 1},    {"intensity", 'F', 4, 1}, {"u1", 'U', 1, 1},
    {"i1", 'I', 1, 2},  {"u2", 'U', 2, 1},  {"i2", 'I', 2, 3},   {"u4", 'U', 4, 1},        {"i4", 'I', 4, 1},
    {"f8", 'F', 8, 2},  {"u8", 'U', 8, 1},  {"i8", 'I', 8, 1},   {"f4", 'F', 4, 2}};

double handValue(const HandField& f, std::size_t i, int k) {
  const double s = (i % 2 ? -1.0 : 1.0) * static_cast<double>(i * 7 + k * 3 + 1);
  if (f.name == "x" || f.name == "y" || f.name == "z") return static_cast<float>(0.01 * s + (f.name == "z" ? 5 : 0));
  if (f.type == 'F') return f.size == 4 ? static_cast<double>(static_cast<float>(s * 0.37)) : s * 0.1234567890123;
  if (f.type == 'U') return static_cast<double>((i * 31 + static_cast<std::size_t>(k)) % (f.size == 1 ? 256 : 60000));
  if (f.size == 1) return static_cast<double>(static_cast<int>(s) % 128);
  if (f.size == 2) return static_cast<double>(static_cast<int>(s) % 32000);
  return s;
}

void putValue(const HandField& f, double v, unsigned char* p) {
  auto put = [&](auto x) { std::memcpy(p, &x, sizeof(x)); };
  if (f.type == 'F') return f.size == 4 ? put(static_cast<float>(v)) : put(v);
  if (f.type == 'U') {
    if (f.size == 1) return put(static_cast<std::uint8_t>(v));
    if (f.size == 2) return put(static_cast<std::uint16_t>(v));
    if (f.size == 4) return put(static_cast<std::uint32_t>(v));
    return put(static_cast<std::uint64_t>(v));
  }
  if (f.size == 1) return put(static_cast<std::int8_t>(v));
  if (f.size == 2) return put(static_cast<std::int16_t>(v));
  if (f.size == 4) return put(static_cast<std::int32_t>(v));
  put(static_cast<std::int64_t>(v));
}

std::string handHeader(std::size_t n, const char* data) {
  std::string fields = "FIELDS", sizes = "SIZE", types = "TYPE", counts = "COUNT";
  for (const HandField& f : kFields) {
    fields += " " + f.name;
    sizes += " " + std::to_string(f.size);
    types += std::string(" ") + f.type;
    counts += " " + std::to_string(f.count);
  }
  return "VERSION 0.7\n" + fields + "\n" + sizes + "\n" + types + "\n" + counts + "\nWIDTH " + std::to_string(n) +
         "\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS " + std::to_string(n) + "\nDATA " + data + "\n";
}

/// Packed records (binary) or the fields one after the other (the body of binary_compressed).
std::string handBody(std::size_t n, bool by_field) {
  std::size_t step = 0;
  for (const HandField& f : kFields) step += static_cast<std::size_t>(f.size * f.count);
  std::string body(n * step, '\0');
  auto* out = reinterpret_cast<unsigned char*>(body.data());
  std::size_t offset = 0;
  for (const HandField& f : kFields) {
    const std::size_t w = static_cast<std::size_t>(f.size * f.count);
    for (std::size_t i = 0; i < n; ++i)
      for (int k = 0; k < f.count; ++k)
        putValue(f, handValue(f, i, k), out + (by_field ? offset * n + i * w : i * step + offset) + k * f.size);
    offset += w;
  }
  return body;
}

/// A valid LZF stream made only of literal runs (control byte = length - 1, at most 32 bytes).
std::string literalLzf(const std::string& raw) {
  std::string out;
  for (std::size_t p = 0; p < raw.size(); p += 32) {
    const std::size_t len = std::min<std::size_t>(32, raw.size() - p);
    out += static_cast<char>(len - 1);
    out.append(raw, p, len);
  }
  return out;
}

std::string compressedFile(std::size_t n) {
  const std::string raw = handBody(n, true), packed = literalLzf(raw);
  const std::uint32_t sizes[2] = {static_cast<std::uint32_t>(packed.size()), static_cast<std::uint32_t>(raw.size())};
  return handHeader(n, "binary_compressed") + std::string(reinterpret_cast<const char*>(sizes), 8) + packed;
}

void expectHandValues(const PointCloud& c, std::size_t n) {
  ASSERT_EQ(c.size(), n);
  ASSERT_TRUE(c.hasIntensity());
  for (const HandField& f : kFields) {
    for (int k = 0; k < f.count; ++k) {
      const std::string name = f.count == 1 ? f.name : f.name + "_" + std::to_string(k);
      for (std::size_t i = 0; i < n; i += 97) {
        const double want = handValue(f, i, k);
        if (f.name == "x" || f.name == "y" || f.name == "z") {
          ASSERT_EQ(c.points[i][f.name[0] - 'x'], static_cast<float>(want)) << name << " point " << i;
        } else if (f.name == "intensity") {
          ASSERT_EQ(c.intensity[i], static_cast<float>(want)) << "point " << i;
        } else {
          ASSERT_NE(c.field(name), nullptr) << name;
          ASSERT_EQ(c.field(name)->values[i], want) << name << " point " << i;
        }
      }
    }
  }
  EXPECT_EQ(c.field("i2_2")->type, FieldType::kI16);
  EXPECT_EQ(c.field("u8")->type, FieldType::kU64);
  EXPECT_EQ(c.field("f8_1")->type, FieldType::kF64);
}

void expectSameAsPcl(const PointCloud& ours, const PointCloud& pcl) {
  ASSERT_EQ(ours.size(), pcl.size());
  ASSERT_EQ(ours.points, pcl.points);
  ASSERT_EQ(ours.intensity, pcl.intensity);
  ASSERT_EQ(ours.fields.size(), pcl.fields.size());
  for (std::size_t k = 0; k < ours.fields.size(); ++k) {
    EXPECT_EQ(ours.fields[k].name, pcl.fields[k].name);
    EXPECT_EQ(ours.fields[k].type, pcl.fields[k].type) << ours.fields[k].name;
    ASSERT_EQ(ours.fields[k].values, pcl.fields[k].values) << ours.fields[k].name;
  }
}

// 150 000 points x 75 bytes: the body spans three 4 MB read chunks, and the last one is partial.
TEST_F(PcdReader, BinaryEveryTypeWithCountsOverManyChunks) {
  const std::size_t n = 150000;
  const fs::path file = writeBytes("all.pcd", handHeader(n, "binary") + handBody(n, false));
  PointCloudReadReport report;
  const PointCloud c = readPointCloud(file, &report);
  EXPECT_EQ(report.format, "pcd binary");
  EXPECT_EQ(report.points_in_file, n);
  expectHandValues(c, n);
  expectSameAsPcl(c, readPcdWithPcl(file));
}

TEST_F(PcdReader, CompressedEveryTypeWithCounts) {
  const std::size_t n = 5000;
  const fs::path file = writeBytes("all_c.pcd", compressedFile(n));
  PointCloudReadReport report;
  const PointCloud c = readPointCloud(file, &report);
  EXPECT_EQ(report.format, "pcd binary_compressed");
  expectHandValues(c, n);
  expectSameAsPcl(c, readPcdWithPcl(file));
  // Our binary and compressed readings of the same values agree too.
  expectSameAsPcl(c, readPointCloud(writeBytes("all_b.pcd", handHeader(n, "binary") + handBody(n, false))));
}

TEST_F(PcdReader, OurCompressedFilesReadByPcl) {
  // Compressible (smooth, repeating) and incompressible (random) columns: long matches, matches
  // at the 8 KB distance limit, and literal runs, all decoded by PCL as by us.
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> u(-50.0f, 50.0f);
  PointCloud cloud;
  const std::size_t n = 60000;
  PointField ring{"ring", FieldType::kU16, {}}, noise{"noise", FieldType::kF64, {}};
  for (std::size_t i = 0; i < n; ++i) {
    cloud.points.emplace_back(static_cast<float>(i % 2048) * 0.01f, u(rng), 1.0f);
    cloud.intensity.push_back(static_cast<float>(i % 5));
    ring.values.push_back(static_cast<double>((i / 3000) % 64));
    noise.values.push_back(static_cast<double>(u(rng)) * 1e-3);
  }
  cloud.fields = {ring, noise};
  const fs::path file = dir_ / "ours_c.pcd";
  writePcd(file, cloud, PcdEncoding::kBinaryCompressed);
  EXPECT_LT(fs::file_size(file), n * 26);  // it did compress
  const PointCloud ours = readPointCloud(file);
  expectSameAsPcl(ours, readPcdWithPcl(file));
  expectSameAsPcl(ours, cloud);
}

TEST_F(PcdReader, TruncatedBodies) {
  const std::size_t n = 70000;  // two read chunks
  const std::string header = handHeader(n, "binary"), whole = header + handBody(n, false);
  for (std::size_t cut : {std::size_t{1}, std::size_t{75}, std::size_t{76}, std::size_t{3000000},
                          whole.size() - header.size() - 10}) {
    const fs::path file = writeBytes("cut" + std::to_string(cut) + ".pcd", whole.substr(0, whole.size() - cut));
    expectOneLineError(file, "truncated: binary data needs", [](const fs::path& f) { readPointCloud(f); });
  }
  const std::string packed = compressedFile(200);
  for (std::size_t cut : {std::size_t{1}, std::size_t{40}, packed.size() / 2}) {
    const fs::path file = writeBytes("ccut" + std::to_string(cut) + ".pcd", packed.substr(0, packed.size() - cut));
    expectOneLineError(file, "truncated", [](const fs::path& f) { readPointCloud(f); });
  }
  // A stream that ends early decodes to too few bytes: corrupt, not a short cloud.
  std::string short_stream = packed;
  const std::size_t body = short_stream.find("DATA binary_compressed\n") + 23;
  std::uint32_t sizes[2] = {0, 0};
  std::memcpy(sizes, &short_stream[body], 8);
  sizes[0] -= 1 + (sizes[1] % 32 == 0 ? 32 : sizes[1] % 32);  // drop the last literal run, whole
  std::memcpy(&short_stream[body], sizes, 8);
  expectOneLineError(writeBytes("cshort.pcd", short_stream), "corrupt", [](const fs::path& f) { readPointCloud(f); });
  // Extra bytes after the body are ignored, as PCL does.
  const PointCloud c = readPointCloud(writeBytes("extra.pcd", whole + "tail"));
  EXPECT_EQ(c.size(), n);
}

TEST_F(PcdReader, RealCompressedCaptureMatchesPcl) {
  const fs::path file = fs::path(MFCALIB_SHARED_DIR) / "data/real/pjlab-p64-road-a/cloud.pcd";
  if (!fs::exists(file)) GTEST_SKIP() << "real capture not found: " << file;
  PointCloud pcl = readPcdWithPcl(file);
  pcl.removeNonFinite();
  expectSameAsPcl(readPointCloud(file), pcl);
}

}  // namespace
}  // namespace mfcalib
