#pragma once
// The ring field of a KITTI .bin capture, derived at load from the firing order
// (mfcalib/core/firing_order.hpp): a KITTI velodyne file stores no ring field, but its points are
// in firing order, laser by laser.
#include <filesystem>

#include "mfcalib/core/capture.hpp"

namespace mfcalib::detail {

/// When `c`'s cloud was read from a KITTI .bin, has no "ring" field and the load asks for one
/// (`options.cloud_fields` unset or naming "ring"): adds "ring" (uint16, 0 = the file's first
/// laser) and a note, or a warning saying why the order does not look like a firing order.
void addRingsFromFiringOrder(Capture& c, const std::filesystem::path& cloud_file, const CaptureLoadOptions& options);

}  // namespace mfcalib::detail
