// The compiled part of the `mfcalib` Python package (mfcalib/_mfcalib). The package's __init__.py
// wraps these functions with keyword arguments and documentation; see docs/python.md.
#include <pybind11/pybind11.h>

#include "mfcalib/core/error.hpp"

namespace mfcalib::py_binding {
namespace py = pybind11;
void registerSim(py::module_& m);
void registerCalibrate(py::module_& m);
void registerValidate(py::module_& m);
void registerImport(py::module_& m);
}  // namespace mfcalib::py_binding

PYBIND11_MODULE(_mfcalib, m) {
  namespace py = pybind11;
  m.doc() = "MFCalib-Sim: scene generator, Livox simulator, MFCalib calibrator, validation, bag import";
  // One exception for every failure of the libraries: its text names the file and the problem.
  py::register_exception<mfcalib::Error>(m, "Error", PyExc_RuntimeError);
  m.attr("__version__") = MFCALIB_VERSION;
  m.attr("scenes_dir") = MFCALIB_SCENES_DIR;  // the bundled scenes, as for the CLI
  mfcalib::py_binding::registerSim(m);
  mfcalib::py_binding::registerCalibrate(m);
  mfcalib::py_binding::registerValidate(m);
  mfcalib::py_binding::registerImport(m);
}
