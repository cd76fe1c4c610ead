// One test per fuzz finding (docs/reliability.md), built from the input that crashed the fuzz
// target, byte for byte. Each must now be refused with a one-line mfcalib::Error or read cleanly;
// under MFCALIB_SANITIZE (scripts/sanitize.sh) the undefined behaviour found must not recur.
#include <gtest/gtest.h>

#include <chrono>
#include <fstream>
#include <string>

#include "cli_run.hpp"
#include "mfcalib/core/camera_io.hpp"
#include "mfcalib/core/error.hpp"
#include "mfcalib/core/extrinsic_io.hpp"
#include "mfcalib/core/capture.hpp"
#include "mfcalib/core/point_cloud_io.hpp"
#include "mfcalib/sim/scene.hpp"

namespace fs = std::filesystem;
using namespace mfcalib;

namespace {

fs::path writeBytes(const std::string& name, const std::string& bytes) {
  const fs::path file = test::freshTempDir("fuzz_regression_" + fs::path(name).stem().string()) / name;
  std::ofstream(file, std::ios::binary) << bytes;
  return file;
}

// A crashing input too large to keep as a literal, stored as base64 text in fuzz_findings/.
std::string base64File(const std::string& name) {
  const std::string text = readText(fs::path(MFCALIB_SOURCE_DIR) / "tests/hardening/fuzz_findings" / name);
  std::string out;
  unsigned buffer = 0;
  int bits = 0;
  for (char c : text) {
    int v = -1;
    if (c >= 'A' && c <= 'Z') v = c - 'A';
    if (c >= 'a' && c <= 'z') v = c - 'a' + 26;
    if (c >= '0' && c <= '9') v = c - '0' + 52;
    if (c == '+') v = 62;
    if (c == '/') v = 63;
    if (v < 0) continue;  // newlines, padding
    buffer = (buffer << 6) | static_cast<unsigned>(v);
    bits += 6;
    if (bits >= 8) {
      bits -= 8;
      out += static_cast<char>((buffer >> bits) & 0xFFu);
    }
  }
  return out;
}

// The reader either succeeds or throws mfcalib::Error naming the file on one line; nothing else.
template <typename F>
void expectCleanOutcome(const fs::path& file, F&& read) {
  try {
    read();
  } catch (const Error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(file.string()), std::string::npos) << what;
    EXPECT_EQ(what.find('\n'), std::string::npos) << what;
  } catch (const std::exception& e) {
    ADD_FAILURE() << "not an mfcalib::Error: " << e.what();
  }
}

}  // namespace

// fuzz_ply, 2026-12-16: "element vertex 0" followed by binary data reached CloudBuilder::gatherInto
// with empty arrays; nullptr + offset (UBSan: applying non-zero offset to null pointer).
TEST(FuzzRegression, PlyWithZeroVerticesIsNoUndefinedBehaviour) {
  const std::string bytes(
    "ply\nformat binary_little_endian 1.0\ncomment written by mfcalib\nelement vertex 0\000\000\000\000\000"
    "\000\000\000\000\000\000\000\000\000\000\000\000\000\000\000\000\000\000\000\000\000\000\000\000\000"
    "\000\000\000\000\000\000\000\000\000\000\000\000\000\000\000\000\000\000\000\000\000\000\000\000\000"
    "\000\000\000\000\000\000\000\000\000\000\000\000\000\000\000\000\000\000\000\000\000\000\000\000\000"
    "\000\000\000\000\000\000\000\000\000\000\000\000\000\000\000\000\000\000\000\000\000\000\000\000\000"
    "\000\0004\nproperty float x\nproperty float y\nproperty float z\nproperty float intensity\nproperty "
    "ushort ring\nproperty double timestamp\nproperty uchar red\nproperty uchar green\nproperty uchar blu"
    "e\nend_header\n\000\000\200\013Z\326A\310d2\000\000\270@ff\346>\315\314\314>\000\000\004B\003\000L7\001"
    "\300\013Z\326A\310d2\000\000\300@\000\000\000?\000\000\000\000\000\000 B\000\000\256G\001\300\013Z\326"
    "A\310d2\000\000\310@\316\314\014?\315\314\314=\000\000<B\001\000\020X\001\300\013Z\326A\310d2\000\000"
    "\320@\232\231\031?\315\314L>\000\000XB\002\000sh\001\300\013Z\326A\310d2\000\000\330@ff&?\232\231\231"
    ">\000\000tB\003\000\325x\001\300\013Z\326A\310d2",
    537);
  ASSERT_EQ(bytes.size(), 537u);
  const fs::path file = writeBytes("crash.ply", bytes);
  expectCleanOutcome(file, [&] { (void)readPointCloud(file); });
  PointCloudReadOptions subset;
  subset.fields = std::vector<std::string>{"intensity"};
  expectCleanOutcome(file, [&] { (void)readPointCloud(file, subset); });
}

// fuzz_camera, 2026-12-16: a Kalibr-like file whose cam0 holds a scalar; yaml-cpp's BadSubscript
// ("operator[] call on a scalar") escaped readCameraFile, and the CLI printed it without the file.
TEST(FuzzRegression, CameraFileOfTheWrongShapeNamesTheFile) {
  const std::string bytes(
      "cam0:\n  c8d\n   dat25, 0., 413.75, 241.5, 0., 0., 1. ]\ndistort\370\370\370\370\370\370\370\370\370"
      "\370\370\370\370\370\370\370\370\370\370\370\370\370\370\370\370\370\370\370\370\370\370\370\370ion_"
      "coef  resolu.inftinn:]\n  distortion_mo, 0.07395907, 0.00019359, 1.7907, 0.00019359, 1.76187114e-05]"
      "\n  resoluti [752, 480]\n",
      220);
  const fs::path file = writeBytes("camera.yaml", bytes);
  expectCleanOutcome(file, [&] { (void)readCameraFile(file); });
  EXPECT_THROW((void)readCameraFile(file), Error);
}

// fuzz_extrinsic, 2026-12-16: frames: 'parent: ... (a quoted scalar, not a map): BadSubscript on
// "parent" escaped readExtrinsicFile.
TEST(FuzzRegression, ExtrinsicFileOfTheWrongShapeNamesTheFile) {
  const std::string bytes(
      "# Extrinsic calibration (mfcalib canonical format, see docs/file-formats.md).\n# T_c, 0, 1]\nT_lidar"
      "_camera:\noi(nts i.infthe camera frame: p_camera = T_camera_lidar * p_lidar.\n# The vedundant keys m"
      "ust agree; readers check them.\nformat: mfcalib-extrinsic/1\nframes: 'parent: \"camera\", child: \"l"
      "idar\"}\nT_camera_lidar:\n  - [0, -1, 0, 0.1]\n  - [0, 0, -1, -0.2]\n  - [1, 0, 0, -0.05]\n  - [0, 0"
      ", 0, 1]\nT_lidar_camera:\n  - [0, 0, 6, 0.05]\n  - [A1, 0, 0, 0.1]\n  - [0, -1, 0, -0.2]\n  - [0, 0,"
      " 0, 1]\ntranslation: {x: 0.1cols -0.2, z: -0.05}  # m, L\276iDAR origin in the camera frame\nquatern"
      "ion: {w: 0.5, wx: 0.5, y: -0.5, z: 0.5}  # rotation of T_camera_lidar\n",
      645);
  const fs::path file = writeBytes("extrinsic.yaml", bytes);
  expectCleanOutcome(file, [&] { (void)readExtrinsicFile(file); });
  EXPECT_THROW((void)readExtrinsicFile(file), Error);
}

// The same class of problem in the other YAML readers, written by hand: a key under a scalar.
TEST(FuzzRegression, ManifestOfTheWrongShapeNamesTheFile) {
  const fs::path file = writeBytes("capture.yaml", "cloud: a.pcd\ncamera: c.yaml\nlidar_model: custom\nbeam: 3\n");
  expectCleanOutcome(file, [&] { (void)readCaptureManifest(file); });
  const fs::path list_key = writeBytes("capture.yaml", "? [a, b]\n: 1\ncloud: a.pcd\ncamera: c.yaml\n");
  expectCleanOutcome(list_key, [&] { (void)readCaptureManifest(list_key); });
}

// fuzz_gltf, 2026-12-16: a .glb whose image lives in a bufferView reaching past the end of its
// buffer. tinygltf 2.7 passes (buffer + offset, byteLength) to the image decoder unchecked, and
// stb_image read past the 1370-byte buffer (ASan: heap-buffer-overflow in stbi_load_from_memory).
// The image callback now checks the range; the scene loads with a warning (grey texture) or is
// refused, and under the sanitizer build nothing reads out of bounds.
TEST(FuzzRegression, GlbImageViewPastItsBufferIsNoOverflow) {
  const std::string bytes = base64File("gltf_stb_overflow.glb.base64");
  ASSERT_EQ(bytes.size(), 7420u);
  const fs::path file = writeBytes("crash.glb", bytes);
  sim::SceneLoadOptions options;
  options.require_rig = false;
  expectCleanOutcome(file, [&] { (void)sim::Scene::load(file, options); });
}

// fuzz_gltf (structure-aware): a 178 KB .glb instancing one 1008-triangle mesh about 2000 times at
// nearly one place. It passed the flattened-triangle budget of the time and made every ray cross
// thousands of surfaces: 12,000 LiDAR pulses and a 64 x 48 image took 32 s and 518 MB (the fuzz
// target's 10 s timeout). Now refused at load, by the triangle budget (and, under it, by the ray
// cost: test_input_limits' gltf_instances_stacked_900), quickly and in one line.
TEST(FuzzRegression, GlbOfStackedInstancesIsRefusedQuickly) {
  const std::string bytes = base64File("gltf_stacked_instances.glb.base64");
  ASSERT_EQ(bytes.size(), 178844u);
  const fs::path file = writeBytes("stacked.glb", bytes);
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_THROW((void)sim::Scene::load(file), Error);
  expectCleanOutcome(file, [&] { (void)sim::Scene::load(file); });
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 10.0);
}
