// Seed corpora for the fuzz targets, written by the project's own writers (and, for the foreign
// intrinsics/extrinsic formats the project only reads, by the small texts below), so that no binary
// file is kept in git. Usage: fuzz_make_seeds OUT_DIR  ->  OUT_DIR/<target>/<seed files>.
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "mfcalib/core/atomic_file.hpp"
#include "mfcalib/core/camera_io.hpp"
#include "mfcalib/core/capture.hpp"
#include "mfcalib/core/extrinsic_io.hpp"
#include "mfcalib/core/point_cloud_io.hpp"
#include "mfcalib/sim/scene_generator.hpp"

namespace fs = std::filesystem;
using namespace mfcalib;

namespace {

// 24 points with intensity, a ring and a time field: small enough for the fuzzer to mutate quickly.
PointCloud smallCloud() {
  PointCloud c;
  for (int i = 0; i < 24; ++i) {
    c.points.emplace_back(1.0f + 0.25f * i, -0.5f + 0.05f * i, 0.1f * (i % 5));
    c.intensity.push_back(static_cast<float>(i * 7 % 100));
  }
  c.addField("ring", FieldType::kU16);  // (addField may move earlier fields: fill one at a time)
  for (int i = 0; i < 24; ++i) c.field("ring")->values[i] = i % 4;
  c.addField("timestamp", FieldType::kF64);
  for (int i = 0; i < 24; ++i) c.field("timestamp")->values[i] = 1.5e9 + 1e-3 * i;
  return c;
}

void writeKittiBin(const fs::path& file, const PointCloud& c) {
  std::vector<float> v;
  for (std::size_t i = 0; i < c.size(); ++i) v.insert(v.end(), {c.points[i].x(), c.points[i].y(), c.points[i].z(), c.intensity[i] / 100.0f});
  writeTextAtomic(file, std::string(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(float)));
}

CameraModel camera(DistortionModel model) {
  CameraModel c;
  c.width = 640;
  c.height = 480;
  c.fx = 412.5;
  c.fy = 413.75;
  c.cx = 318.25;
  c.cy = 241.5;
  c.model = model;
  const std::vector<double> all = {-0.28, 0.07, 0.0012, -0.0004, 0.01, 0.002, -0.001, 0.0005};
  c.distortion.assign(all.begin(), all.begin() + static_cast<long>(distortionSize(model)));
  return c;
}

// The foreign intrinsics formats (docs/file-formats.md): one small example each.
const std::vector<std::pair<std::string, std::string>> kForeignCameras = {
    {"ros.yaml",
     "image_width: 640\nimage_height: 480\ncamera_name: cam\ncamera_matrix:\n  rows: 3\n  cols: 3\n"
     "  data: [412.5, 0, 318.25, 0, 413.75, 241.5, 0, 0, 1]\ndistortion_model: plumb_bob\n"
     "distortion_coefficients:\n  rows: 1\n  cols: 5\n  data: [-0.28, 0.07, 0.0012, -0.0004, 0.01]\n"},
    {"opencv.yaml",
     "%YAML:1.0\n---\nimage_width: 640\nimage_height: 480\ncamera_matrix: !!opencv-matrix\n   rows: 3\n"
     "   cols: 3\n   dt: d\n   data: [ 412.5, 0., 318.25, 0., 413.75, 241.5, 0., 0., 1. ]\n"
     "distortion_coefficients: !!opencv-matrix\n   rows: 1\n   cols: 5\n   dt: d\n"
     "   data: [ -0.28, 0.07, 0.0012, -0.0004, 0.01 ]\n"},
    {"kalibr.yaml",
     "cam0:\n  camera_model: pinhole\n  intrinsics: [458.654, 457.296, 367.215, 248.375]\n"
     "  distortion_model: radtan\n  distortion_coeffs: [-0.28340811, 0.07395907, 0.00019359, 1.76187114e-05]\n"
     "  resolution: [752, 480]\n"},
    {"kitti.txt",
     "P0: 7.215377e+02 0 6.095593e+02 0 0 7.215377e+02 1.728540e+02 0 0 0 1 0\n"
     "P2: 7.215377e+02 0 6.095593e+02 4.485728e+01 0 7.215377e+02 1.728540e+02 2.163791e-01 0 0 1 2.745884e-03\n"
     "R0_rect: 9.999239e-01 9.837760e-03 -7.445048e-03 -9.869795e-03 9.999421e-01 -4.278459e-03 "
     "7.402527e-03 4.351614e-03 9.999631e-01\n"
     "Tr_velo_to_cam: 7.533745e-03 -9.999714e-01 -6.166020e-04 -4.069766e-03 1.480249e-02 7.280733e-04 "
     "-9.998902e-01 -7.631618e-02 9.998621e-01 7.523790e-03 1.480755e-02 -2.717806e-01\n"},
    {"opencalib.txt",
     "K: 2152.8 0 971.3 0 2155.5 605.9 0 0 1\nD: -0.1192 0.162 0.00073985 0.0014\n"
     "T: 0.0188623 -0.999822 -9.36529e-05 -0.0323222 0.0288601 0.000638227 -0.999583 -0.396685 "
     "0.999405 0.0188516 0.028867 -0.0869361\n"},
    {"opencalib.json",
     "{\"center_camera-intrinsic\": {\"sensor_name\": \"center_camera\", \"param\": {\"img_dist_w\": 1920, "
     "\"img_dist_h\": 1200, \"cam_K\": {\"rows\": 3, \"cols\": 3, \"type\": 6, \"data\": [[2109.75, 0, 949.8], "
     "[0, 2071.7, 576.2], [0, 0, 1]]}, \"cam_dist\": {\"rows\": 1, \"cols\": 5, \"type\": 6, "
     "\"data\": [[-0.108, 0.138, -0.0037, -0.0048, 0]]}}}}\n"},
};

const std::vector<std::pair<std::string, std::string>> kForeignExtrinsics = {
    {"matrix4.txt", "0 -1 0 0.1\n0 0 -1 -0.2\n1 0 0 -0.05\n0 0 0 1\n"},
    {"matrix12.txt", "0, -1, 0, 0.1, 0, 0, -1, -0.2, 1, 0, 0, -0.05\n"},
    {"kitti_line.txt", "Tr_velo_to_cam: 0 -1 0 0.1 0 0 -1 -0.2 1 0 0 -0.05\n"},
    {"opencalib_extrinsic.json",
     "{\"top_center_lidar-to-center_camera-extrinsic\": {\"sensor_name\": \"top_center_lidar\", "
     "\"target_sensor_name\": \"center_camera\", \"device_type\": \"relational\", \"param\": {\"time_lag\": 0, "
     "\"sensor_calib\": {\"rows\": 4, \"cols\": 4, \"type\": 6, \"continuous\": true, \"data\": [[0, -1, 0, 0.1], "
     "[0, 0, -1, -0.2], [1, 0, 0, -0.05], [0, 0, 0, 1]]}}}}\n"},
};

// The smallest useful .gltf: one triangle, buffer embedded as a data: URI (base64 by hand, since
// tinygltf's writer is not needed for it), a node named "lidar" and one named "camera".
std::string base64(const std::string& in) {
  static const char* t = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  for (std::size_t i = 0; i < in.size(); i += 3) {
    unsigned v = static_cast<unsigned char>(in[i]) << 16;
    if (i + 1 < in.size()) v |= static_cast<unsigned char>(in[i + 1]) << 8;
    if (i + 2 < in.size()) v |= static_cast<unsigned char>(in[i + 2]);
    out += t[(v >> 18) & 63];
    out += t[(v >> 12) & 63];
    out += i + 1 < in.size() ? t[(v >> 6) & 63] : '=';
    out += i + 2 < in.size() ? t[v & 63] : '=';
  }
  return out;
}

std::string triangleGltf() {
  const float pos[9] = {0, 0, 5, 1, 0, 5, 0, 1, 5};
  const std::uint16_t idx[4] = {0, 1, 2, 0};
  std::string bytes(reinterpret_cast<const char*>(pos), sizeof pos);
  bytes.append(reinterpret_cast<const char*>(idx), sizeof idx);
  return "{\"asset\":{\"version\":\"2.0\"},\"scene\":0,\"scenes\":[{\"nodes\":[0,1,2]}],"
         "\"nodes\":[{\"mesh\":0,\"name\":\"wall\"},{\"name\":\"lidar\",\"translation\":[0,0,0]},"
         "{\"name\":\"camera\",\"rotation\":[0,1,0,0]}],"
         "\"meshes\":[{\"primitives\":[{\"attributes\":{\"POSITION\":0},\"indices\":1,\"material\":0}]}],"
         "\"materials\":[{\"pbrMetallicRoughness\":{\"baseColorFactor\":[0.8,0.8,0.8,1]},"
         "\"extras\":{\"lidar_reflectivity\":0.4}}],"
         "\"accessors\":[{\"bufferView\":0,\"componentType\":5126,\"count\":3,\"type\":\"VEC3\","
         "\"min\":[0,0,5],\"max\":[1,1,5]},{\"bufferView\":1,\"componentType\":5123,\"count\":3,\"type\":\"SCALAR\"}],"
         "\"bufferViews\":[{\"buffer\":0,\"byteOffset\":0,\"byteLength\":36},{\"buffer\":0,\"byteOffset\":36,\"byteLength\":6}],"
         "\"buffers\":[{\"byteLength\":44,\"uri\":\"data:application/octet-stream;base64," + base64(bytes) + "\"}]}\n";
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: fuzz_make_seeds OUT_DIR\n");
    return 2;
  }
  const fs::path out = argv[1];
  try {
    const PointCloud cloud = smallCloud();
    writePcd(out / "pcd/ascii.pcd", cloud, PcdEncoding::kAscii);
    writePcd(out / "pcd/binary.pcd", cloud, PcdEncoding::kBinary);
    writePcd(out / "pcd/binary_compressed.pcd", cloud, PcdEncoding::kBinaryCompressed);
    writePly(out / "ply/plain.ply", cloud);
    writePly(out / "ply/rgb.ply", cloud, std::vector<std::array<std::uint8_t, 3>>(cloud.size(), {200, 100, 50}));
    // An ascii PLY: the writer makes binary ones only.
    std::string ascii = "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
                        "property float z\nproperty uchar intensity\nend_header\n1 2 3 4\n5 6 7 8\n9 10 11 12\n";
    writeTextAtomic(out / "ply/ascii.ply", ascii);
    writeKittiBin(out / "kitti_bin/scan.bin", cloud);

    writeCameraYaml(out / "camera/none.yaml", camera(DistortionModel::kNone));
    writeCameraYaml(out / "camera/plumb_bob.yaml", camera(DistortionModel::kPlumbBob));
    writeCameraYaml(out / "camera/rational.yaml", camera(DistortionModel::kRationalPolynomial));
    writeCameraYaml(out / "camera/equidistant.yaml", camera(DistortionModel::kEquidistant));
    for (const auto& [name, text] : kForeignCameras) writeTextAtomic(out / "camera" / name, text);

    Extrinsic e;
    e.T_camera_lidar.linear() << 0, -1, 0, 0, 0, -1, 1, 0, 0;
    e.T_camera_lidar.translation() << 0.1, -0.2, -0.05;
    writeExtrinsicFile(out / "extrinsic/canonical.yaml", e);
    writeExtrinsicFile(out / "extrinsic/canonical.json", e);
    for (const auto& [name, text] : kForeignExtrinsics) writeTextAtomic(out / "extrinsic" / name, text);
    for (const auto& [name, text] : kForeignCameras)  // the calib files that carry a transform
      if (name == "kitti.txt" || name == "opencalib.txt") writeTextAtomic(out / "extrinsic" / name, text);

    CaptureManifest m;
    m.dir = out / "manifest/full";
    m.lidar_model = "avia";
    m.cloud = "cloud.pcd";
    m.image = "image.png";
    m.camera = "camera.yaml";
    m.initial_extrinsic = fs::path("initial.yaml");
    m.ground_truth = fs::path("ground_truth.yaml");
    m.integration_time_s = 10.0;
    writeCaptureManifest(m);
    CaptureManifest custom = m;
    custom.dir = out / "manifest/custom";
    custom.lidar_model = "custom";
    custom.custom_beam = BeamModel{};
    writeCaptureManifest(custom);
    // The fuzzer reads single files: flatten manifest/*/capture.yaml to manifest/*.yaml.
    for (const char* n : {"full", "custom"}) {
      fs::rename(out / "manifest" / n / "capture.yaml", out / "manifest" / (std::string(n) + ".yaml"));
      fs::remove(out / "manifest" / n);
    }

    writeTextAtomic(out / "gltf/triangle.gltf", triangleGltf());
    sim::SceneGeneratorOptions so;
    so.kind = "degenerate";
    so.texture_size = 64;
    const auto glb = sim::encodeGlb(sim::generateScene(so));
    writeTextAtomic(out / "gltf/degenerate.glb", std::string(glb.begin(), glb.end()));
  } catch (const std::exception& ex) {
    std::fprintf(stderr, "fuzz_make_seeds: %s\n", ex.what());
    return 1;
  }
  return 0;
}
