// mfcalib.calibrate: the calibrator through its facade only (pipeline.hpp, the config-text
// functions, resultToJson), so that a change inside calib/ does not reach the binding. The GIL is
// released for the whole run.
#include <pybind11/eigen.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <optional>

#include "mfcalib/calib/io/config.hpp"
#include "mfcalib/calib/io/result_json.hpp"
#include "mfcalib/calib/pipeline.hpp"
#include "mfcalib/core/capture.hpp"
#include "mfcalib/core/error.hpp"
#include "mfcalib/core/metrics.hpp"

namespace mfcalib::py_binding {

namespace py = pybind11;

namespace {

/// result.json's text for a run from `initial` (else the first capture's initial extrinsic, else its
/// ground truth when a perturbation is asked for), perturbed by exactly perturb_deg / perturb_cm.
std::string calibrateJson(const std::vector<std::string>& dirs, const std::optional<Eigen::Matrix4d>& initial,
                          double perturb_deg, double perturb_cm, std::uint64_t seed, const std::string& config_yaml) {
  if (dirs.empty()) throw Error("calibrate: no capture folder given");
  calib::PipelineOptions options;
  if (!config_yaml.empty()) {
    calib::applyConfigText(config_yaml, "config", &options);
  }
  options.check();
  std::vector<Capture> captures;
  for (const auto& d : dirs) captures.push_back(loadCapture(readCaptureManifest(d), calib::pipelineLoadOptions(options)));
  const Capture& first = captures.front();
  const bool perturb = perturb_deg > 0.0 || perturb_cm > 0.0;
  if (perturb_deg < 0.0 || perturb_cm < 0.0) throw Error("calibrate: perturb_deg and perturb_cm must be >= 0");
  std::optional<Isometry3d> start;
  if (initial) {
    Isometry3d T = Isometry3d::Identity();
    T.matrix() = *initial;
    start = T;
  } else if (first.initial) {
    start = first.initial->T_camera_lidar;
  } else if (perturb && first.ground_truth) {
    start = first.ground_truth->T_camera_lidar;
  }
  if (!start) throw Error("calibrate: no start: give initial=, a capture with initial_extrinsic, or a perturbation of its ground truth");
  const Isometry3d T0 = perturb ? applyPerturbation(*start, makePerturbation(perturb_deg, perturb_cm / 100.0, seed)) : *start;
  return calib::resultToJson(calib::runPipeline(captures, T0, options).result);
}

}  // namespace

void registerCalibrate(py::module_& m) {
  m.def("_calibrate", &calibrateJson, py::arg("captures"), py::arg("initial"), py::arg("perturb_deg"), py::arg("perturb_cm"),
        py::arg("seed"), py::arg("config"), py::call_guard<py::gil_scoped_release>(),
        "result.json's text for the captures (see mfcalib.calibrate)");
}

}  // namespace mfcalib::py_binding
