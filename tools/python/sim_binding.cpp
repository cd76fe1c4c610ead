// mfcalib.generate_scene, mfcalib.simulate, mfcalib.load_capture and the cloud files: the scene
// generator, the simulator and the capture folders. Work runs without the GIL; numpy arrays are
// made after it is taken back.
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "arrays.hpp"
#include "mfcalib/core/capture.hpp"
#include "mfcalib/core/error.hpp"
#include "mfcalib/core/metrics.hpp"
#include "mfcalib/core/point_cloud_io.hpp"
#include "mfcalib/sim/scene_generator.hpp"
#include "mfcalib/sim/simulate.hpp"

namespace mfcalib::py_binding {

namespace {

py::dict generateScene(const std::string& kind, const std::string& path, std::uint64_t seed, double size, int texture_size) {
  sim::SceneGeneratorOptions o;
  o.kind = kind;
  o.seed = seed;
  o.size = size;
  o.texture_size = texture_size;
  sim::SceneWriteResult w;
  Isometry3d T;
  int width = 0, height = 0;
  double fx = 0;
  {
    py::gil_scoped_release release;
    const sim::GeneratedScene scene = sim::generateScene(o);
    w = sim::writeSceneGlb(scene, path);
    T = scene.T_camera_lidar();
    width = scene.image_width;
    height = scene.image_height;
    fx = scene.camera_fx;
  }
  py::dict d;
  d["file"] = w.file.string();
  d["bytes"] = w.bytes;
  d["triangles"] = w.triangles;
  d["meshes"] = w.meshes;
  d["edges"] = w.edges;
  d["T_camera_lidar"] = poseToNumpy(T);
  d["image_width"] = width;
  d["image_height"] = height;
  d["camera_fx"] = fx;
  return d;
}

std::string simulateJson(const std::string& scene, const std::string& output, const std::string& lidar_model, double time_s,
                         int sub_rays, int edge_sub_rays, int width, int height, int samples_per_pixel,
                         const std::string& distortion, std::uint64_t seed, bool image) {
  sim::SimulateOptions o;
  o.scene = scene;
  o.output_dir = output;
  o.lidar_model = lidar_model;
  o.lidar.integration_time_s = time_s;
  o.lidar.sub_rays = sub_rays;
  o.lidar.edge_sub_rays = edge_sub_rays;
  o.lidar.seed = seed;
  o.camera.enabled = image;
  o.camera.width = width;
  o.camera.height = height;
  o.camera.distortion = distortion;
  o.render.samples_per_pixel = samples_per_pixel;
  o.render.seed = seed;
  return sim::simulateCapture(o).toJson();
}

py::dict loadCaptureDict(const std::string& dir, const std::optional<std::vector<std::string>>& fields) {
  Capture c;
  Image8 image;
  {
    py::gil_scoped_release release;
    CaptureLoadOptions o;
    o.cloud_fields = fields;
    c = loadCapture(readCaptureManifest(dir), o);
    if (!c.manifest.image.empty()) image = readImage8(c.manifest.resolve(c.manifest.image));
  }
  py::dict d;
  d["dir"] = dir;
  d["lidar_model"] = c.manifest.lidar_model;
  d["cloud"] = cloudToNumpy(c.cloud);
  d["image"] = c.manifest.image.empty() ? py::object(py::none()) : py::object(imageToNumpy(image));
  d["camera"] = cameraToDict(c.camera.camera);
  d["initial"] = c.initial ? py::object(poseToNumpy(c.initial->T_camera_lidar)) : py::object(py::none());
  d["ground_truth"] = c.ground_truth ? py::object(poseToNumpy(c.ground_truth->T_camera_lidar)) : py::object(py::none());
  d["integration_time_s"] = c.manifest.integration_time_s ? py::object(py::float_(*c.manifest.integration_time_s)) : py::object(py::none());
  d["warnings"] = c.warnings;
  return d;
}

py::array readCloud(const std::string& file, const std::optional<std::vector<std::string>>& fields) {
  PointCloud c;
  {
    py::gil_scoped_release release;
    PointCloudReadOptions o;
    o.fields = fields;
    c = readPointCloud(file, o);
  }
  return cloudToNumpy(c);
}

void writeCloud(const std::string& file, const py::array& cloud, bool ascii) {
  const PointCloud c = cloudFromNumpy(cloud);
  py::gil_scoped_release release;
  writePcd(file, c, ascii ? PcdEncoding::kAscii : PcdEncoding::kBinary);
}

}  // namespace

void registerSim(py::module_& m) {
  m.def("scene_kinds", []() {
    py::list out;
    for (const auto& k : sim::sceneKinds()) out.append(py::dict(py::arg("name") = k.name, py::arg("description") = k.description,
                                                                py::arg("edge_mix") = k.edge_mix));
    return out;
  });
  m.def("_generate_scene", &generateScene, py::arg("kind"), py::arg("path"), py::arg("seed"), py::arg("size"),
        py::arg("texture_size"));
  m.def("_simulate", &simulateJson, py::arg("scene"), py::arg("output"), py::arg("lidar_model"), py::arg("time_s"),
        py::arg("sub_rays"), py::arg("edge_sub_rays"), py::arg("width"), py::arg("height"), py::arg("samples_per_pixel"),
        py::arg("distortion"), py::arg("seed"), py::arg("image"), py::call_guard<py::gil_scoped_release>());
  m.def("_load_capture", &loadCaptureDict, py::arg("dir"), py::arg("fields"));
  m.def("read_point_cloud", &readCloud, py::arg("file"), py::arg("fields") = py::none(),
        "A PCD, PLY or KITTI .bin cloud as a numpy structured array (x y z, intensity, then the file's fields); "
        "`fields` limits the fields read besides x y z.");
  m.def("write_point_cloud", &writeCloud, py::arg("file"), py::arg("cloud"), py::arg("ascii") = false,
        "Writes a structured array with fields x y z (and any others) as a PCD file, atomically.");
  m.def("perturb", [](const py::array_t<double>& T, double deg, double cm, std::uint64_t seed) {
          return poseToNumpy(applyPerturbation(poseFromNumpy(T), makePerturbation(deg, cm / 100.0, seed)));
        }, py::arg("T"), py::arg("deg"), py::arg("cm"), py::arg("seed") = 0,
        "T moved by exactly `deg` degrees about a random axis and `cm` centimetres in a random direction (seeded).");
  m.def("pose_error", [](const py::array_t<double>& T, const py::array_t<double>& T_gt) {
          const PoseError e = poseError(poseFromNumpy(T), poseFromNumpy(T_gt));
          return py::make_tuple(e.rotation_deg, e.translation_cm);
        }, py::arg("T"), py::arg("T_gt"), "(rotation error in degrees, translation error in centimetres) of T against T_gt.");
}

}  // namespace mfcalib::py_binding
