// mfcalib.import_bag and mfcalib.bag_info: bags to capture folders (docs/ros-bags.md). Without the GIL.
#include <pybind11/pybind11.h>

#include "import/bag.hpp"
#include "import/bag_import.hpp"
#include "mfcalib/core/error.hpp"

namespace mfcalib::py_binding {

namespace py = pybind11;

void registerImport(py::module_& m) {
  m.def("_import_bag", [](const std::string& bag, const std::string& output, const std::string& lidar_topic,
                          const std::string& image_topic, const std::string& camera_info_topic, double seconds, double start,
                          const std::string& image, double max_image_shift_px, const std::string& lidar_model) {
    bag::ImportOptions o;
    o.lidar_topic = lidar_topic;
    o.image_topic = image_topic;
    o.camera_info_topic = camera_info_topic;
    o.seconds = seconds;
    o.start_s = start;
    if (image != "nearest" && image != "mean") throw Error("import_bag: image must be 'nearest' or 'mean'");
    o.image = image == "mean" ? bag::ImportOptions::ImageChoice::kMean : bag::ImportOptions::ImageChoice::kNearest;
    o.max_image_shift_px = max_image_shift_px;
    o.lidar_model = lidar_model;
    py::gil_scoped_release release;
    return bag::importBag(bag, output, o).toJson();
  });
  m.def("_bag_info", [](const std::string& bag) {
    py::gil_scoped_release release;
    return bag::bagInfoJson(*bag::openBag(bag));
  });
}

}  // namespace mfcalib::py_binding
