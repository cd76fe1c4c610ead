// Malformed point cloud files: each one must give one mfcalib::Error naming the file and the
// problem, never a crash, a hang, a console message or a silently wrong cloud.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstring>
#include <filesystem>
#include <fstream>

#include "mfcalib/core/error.hpp"
#include "mfcalib/core/point_cloud_io.hpp"

namespace mfcalib {
namespace {

namespace fs = std::filesystem;

class Malformed : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("mfcalib_pcbad_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  fs::path write(const std::string& name, const std::string& bytes) const {
    const fs::path p = dir_ / name;
    std::ofstream(p, std::ios::binary).write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    return p;
  }
  /// readPointCloud(file) throws an Error naming the file and containing `problem`.
  static void expectRejected(const fs::path& file, const std::string& problem) {
    try {
      readPointCloud(file);
      ADD_FAILURE() << file << ": expected mfcalib::Error containing '" << problem << "'";
    } catch (const Error& e) {
      const std::string msg = e.what();
      EXPECT_NE(msg.find(file.string()), std::string::npos) << msg;
      EXPECT_NE(msg.find(problem), std::string::npos) << "expected '" << problem << "' in: " << msg;
      EXPECT_EQ(msg.find('\n'), std::string::npos) << "one line: " << msg;
    }
  }
  std::string goodPcd(PcdEncoding encoding, std::size_t n = 50) const {
    PointCloud c;
    for (std::size_t i = 0; i < n; ++i) c.points.emplace_back(static_cast<float>(i), 1.0f, 2.0f);
    c.addField("ring", FieldType::kU16, 3.0);
    const fs::path p = dir_ / "good.pcd";
    writePcd(p, c, encoding);
    std::ifstream in(p, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), {});
  }
  fs::path dir_;
};

std::string pcdHeader(const std::string& fields, const std::string& size, const std::string& type,
                      const std::string& rest = "WIDTH 2\nHEIGHT 1\nPOINTS 2\nDATA ascii\n") {
  return "VERSION 0.7\nFIELDS " + fields + "\nSIZE " + size + "\nTYPE " + type + "\n" + rest;
}

TEST_F(Malformed, MissingEmptyFolderAndExtension) {
  expectRejected(dir_ / "nope.pcd", "does not exist");
  expectRejected(write("empty.pcd", ""), "empty");
  expectRejected(write("empty.ply", ""), "empty");
  expectRejected(write("empty.bin", ""), "empty");
  fs::create_directories(dir_ / "folder.pcd");
  expectRejected(dir_ / "folder.pcd", "folder");
  expectRejected(write("cloud.xyz", "1 2 3\n"), "unknown point cloud extension");
}

TEST_F(Malformed, ContentDisagreesWithExtension) {
  expectRejected(write("really_ply.pcd", "ply\nformat ascii 1.0\nelement vertex 0\nend_header\n"),
                 "the content is PLY");
  expectRejected(write("really_pcd.ply", pcdHeader("x y z", "4 4 4", "F F F") + "1 2 3\n4 5 6\n"),
                 "the content is PCD");
  expectRejected(write("really_pcd.bin", pcdHeader("x y z", "4 4 4", "F F F") + "1 2 3\n4 5 6\n"),
                 "the content is PCD");
  expectRejected(write("text.pcd", "hello world\n"), "not a PCD file");
}

TEST_F(Malformed, PcdHeaderProblems) {
  expectRejected(write("sizes.pcd", pcdHeader("x y z intensity", "4 4 4", "F F F F")),
                 "FIELDS lists 4 fields but SIZE lists 3");
  expectRejected(write("types.pcd", pcdHeader("x y z", "4 4 4", "F F")), "FIELDS lists 3 fields but TYPE lists 2");
  expectRejected(write("counts.pcd", pcdHeader("x y z", "4 4 4", "F F F", "COUNT 1 1\nWIDTH 1\nPOINTS 1\nDATA ascii\n")),
                 "but COUNT lists 2");
  expectRejected(write("typeq.pcd", pcdHeader("x y z", "4 4 4", "F F Q")), "TYPE Q");
  expectRejected(write("size3.pcd", pcdHeader("x y z", "4 4 3", "F F F")), "TYPE F with SIZE 3");
  expectRejected(write("points.pcd", pcdHeader("x y z", "4 4 4", "F F F", "WIDTH 5\nHEIGHT 2\nPOINTS 9\nDATA ascii\n")),
                 "POINTS 9 is not WIDTH x HEIGHT");
  expectRejected(write("noz.pcd", pcdHeader("x y intensity", "4 4 4", "F F F")), "no field 'z'");
  expectRejected(write("data.pcd", pcdHeader("x y z", "4 4 4", "F F F", "WIDTH 1\nPOINTS 1\nDATA zip\n")),
                 "DATA 'zip'");
  expectRejected(write("nodata.pcd", pcdHeader("x y z", "4 4 4", "F F F", "WIDTH 1\nPOINTS 1\n")), "no DATA line");
  expectRejected(write("order.pcd", "VERSION 0.7\nFIELDS x y z\nTYPE F F F\nSIZE 4 4 4\nWIDTH 1\nPOINTS 1\nDATA ascii\n"),
                 "SIZE must come before TYPE");
  expectRejected(write("dup.pcd", pcdHeader("x y z x", "4 4 4 4", "F F F F")), "'x' appears twice");
  expectRejected(write("width.pcd", pcdHeader("x y z", "4 4 4", "F F F", "WIDTH -3\nPOINTS 1\nDATA ascii\n")),
                 "WIDTH needs one non-negative integer");
}

TEST_F(Malformed, PcdAsciiBodyProblems) {
  const std::string h = pcdHeader("x y z ring", "4 4 4 1", "F F F U");
  expectRejected(write("short_line.pcd", h + "1 2 3 4\n1 2 3\n"), "line 10: point 1 has 3 values");
  expectRejected(write("long_line.pcd", h + "1 2 3 4 5\n1 2 3 4\n"), "more values");
  expectRejected(write("word.pcd", h + "1 2 abc 4\n1 2 3 4\n"), "'abc' is not a number");
  expectRejected(write("few_lines.pcd", h + "1 2 3 4\n"), "POINTS is 2 but the file has 1 data lines");
  expectRejected(write("many_lines.pcd", h + "1 2 3 4\n1 2 3 4\n1 2 3 4\n"), "more data lines than POINTS");
  expectRejected(write("overflow.pcd", h + "1 2 3 4\n1 2 3 256\n"), "does not fit uint8");
  // A header promising 10^12 points over a few bytes is refused before anything is allocated.
  expectRejected(write("huge.pcd", pcdHeader("x y z", "4 4 4", "F F F",
                                             "WIDTH 1000000000000\nPOINTS 1000000000000\nDATA ascii\n1 2 3\n")),
                 "truncated");
}

TEST_F(Malformed, PcdBinaryBodyProblems) {
  const std::string binary = goodPcd(PcdEncoding::kBinary);
  expectRejected(write("trunc.pcd", binary.substr(0, binary.size() - 7)), "truncated: binary data needs 700 bytes");
  const std::string huge = pcdHeader("x y z", "4 4 4", "F F F", "WIDTH 100000000\nPOINTS 100000000\nDATA binary\n");
  expectRejected(write("huge.pcd", huge + std::string(64, '\0')), "truncated");

  const std::string packed = goodPcd(PcdEncoding::kBinaryCompressed);
  const std::size_t body = packed.find("DATA binary_compressed\n") + 23;
  expectRejected(write("ctrunc.pcd", packed.substr(0, packed.size() - 5)), "truncated: compressed block");
  expectRejected(write("cnosizes.pcd", packed.substr(0, body + 5)), "no block sizes");
  std::string wrong_size = packed;
  const std::uint32_t bogus = 12345;
  std::memcpy(&wrong_size[body + 4], &bogus, 4);
  expectRejected(write("csize.pcd", wrong_size), "block says 12345 uncompressed bytes");
  std::string implausible = packed;
  const std::uint32_t one = 1;
  std::memcpy(&implausible[body], &one, 4);
  expectRejected(write("cratio.pcd", implausible), "implausible");
  // A back-reference before the start of the output is caught by the LZF decoder.
  std::string corrupt = packed;
  corrupt[body + 8] = static_cast<char>(0xFF);
  corrupt[body + 9] = static_cast<char>(0xFF);
  corrupt[body + 10] = static_cast<char>(0xFF);
  expectRejected(write("ccorrupt.pcd", corrupt), "corrupt");
}

TEST_F(Malformed, PlyProblems) {
  const std::string h3 = "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\n"
                         "property float y\nproperty float z\nend_header\n";
  expectRejected(write("trunc.ply", h3 + std::string(30, '\0')), "truncated");
  const std::string a3 = "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
                         "property float z\nend_header\n";
  expectRejected(write("atrunc.ply", a3 + "1 2 3\n4 5 6\n7 8\n"), "truncated: the body ends inside vertex 2 of 3");
  expectRejected(write("aword.ply", a3 + "1 2 3\n4 x 6\n7 8 9\n"), "vertex 1: 'x");
  expectRejected(write("noend.ply", "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\n"), "no end_header");
  expectRejected(write("format.ply", "ply\nformat binary_middle_endian 1.0\nend_header\n"), "unknown format");
  expectRejected(write("novertex.ply", "ply\nformat ascii 1.0\nelement face 0\nend_header\n"), "no vertex element");
  expectRejected(write("noz.ply", "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\n"
                                  "end_header\n1 2\n"),
                 "no field 'z'");
  expectRejected(write("type.ply", "ply\nformat ascii 1.0\nelement vertex 1\nproperty quad x\nend_header\n"),
                 "unknown property type 'quad'");
  // Faces before the vertices whose lists run past the end of the file.
  expectRejected(write("faces.ply", "ply\nformat binary_little_endian 1.0\nelement face 2\n"
                                    "property list uchar int vertex_indices\nelement vertex 1\nproperty float x\n"
                                    "property float y\nproperty float z\nend_header\n\x03" + std::string(5, '\0')),
                 "truncated: the body ends inside face 0 of 2");
  expectRejected(write("huge.ply", "ply\nformat binary_little_endian 1.0\nelement vertex 999999999999\n"
                                   "property float x\nproperty float y\nproperty float z\nend_header\n" +
                                       std::string(24, '\0')),
                 "truncated");
}

// Every prefix length and a sweep of byte flips over the headers: either a clean Error or a
// successful read, never a crash, a hang or another exception type.
TEST_F(Malformed, TruncationsAndByteFlipsNeverCrash) {
  PointCloud c;
  for (int i = 0; i < 40; ++i) c.points.emplace_back(static_cast<float>(i), 1.0f, 2.0f);
  c.intensity.assign(40, 3.0f);
  c.addField("ring", FieldType::kU8, 5.0);
  const fs::path src = dir_ / "src.dat";
  std::vector<std::pair<std::string, std::string>> files;  // extension, bytes
  auto slurp = [&](const char* ext) {
    std::ifstream in(src, std::ios::binary);
    files.emplace_back(ext, std::string(std::istreambuf_iterator<char>(in), {}));
  };
  for (PcdEncoding e : {PcdEncoding::kAscii, PcdEncoding::kBinary, PcdEncoding::kBinaryCompressed}) {
    writePcd(src, c, e);
    slurp(".pcd");
  }
  writePly(src, c);
  slurp(".ply");
  std::size_t rejected = 0, read = 0;
  auto attempt = [&](const std::string& ext, const std::string& bytes) {
    const fs::path file = write("fuzz" + ext, bytes);
    try {
      readPointCloud(file);
      ++read;
    } catch (const Error& e) {
      ++rejected;
      ASSERT_NE(std::string(e.what()).find(file.string()), std::string::npos) << e.what();
    }
  };
  for (const auto& [ext, bytes] : files) {
    for (std::size_t len = 0; len < bytes.size(); len += 7) attempt(ext, bytes.substr(0, len));
    const std::size_t header = std::min<std::size_t>(bytes.size(), 260);
    for (std::size_t k = 0; k < header; k += 3) {
      std::string flipped = bytes;
      flipped[k] = static_cast<char>(flipped[k] ^ 0x5A);
      attempt(ext, flipped);
    }
  }
  EXPECT_GT(rejected, 100u);
  EXPECT_GT(read, 0u);
}

TEST_F(Malformed, KittiSizeNotMultipleOf16) {
  expectRejected(write("000001.bin", std::string(16 * 3 + 5, '\0')), "not a multiple of 16");
}

}  // namespace
}  // namespace mfcalib
