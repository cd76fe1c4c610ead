#pragma once
// The option registry's protocol. Every options struct of the calibrator lists its options once, in
// a member template `visit`, each with its key, its unit and a one-line meaning; its default is the
// member's initialiser. The configuration reader (io/config.hpp), the effective configuration in
// result.json and the option table of docs/calibrator.md (`mfcalib options --markdown`) are all made
// by visitors walking these lists, so a name, a default, a unit and a meaning exist in one place.
//
//   template <class V> void visit(V& v) {
//     v.option("kappa", kappa, "pixels", "image-edge pixels fitted to a line per LiDAR point");
//     v.choice("loss", loss, kRobustLossNames, "robust loss on the whitened residuals");
//     v.group("plane", plane, "plane fitting in each voxel");   // keys "plane.*"
//   }
//
// A visitor V provides:
//   option(key, T& value, unit, meaning)      T: bool, an integer type, double or std::string
//   choice(key, E& value, names, meaning)     E an enum whose values are 0..N-1 in `names` order
//   flags(key, std::array<bool, N>&, names, meaning)   a list of the names whose flag is set
//   optionalField(key, std::optional<S>&, double S::*member, unit, meaning)
//       one field of an optional struct: giving any of them creates it (from S's defaults)
//   group(key, Sub& sub, meaning)             Sub another struct with visit(); keys "key.*"
// Units are written out ("m", "deg", "px", "cm", "points", "rounds", "" for a pure number or a
// switch). Meanings are one line (under 200 characters) of what the option does; why a default is
// what it is belongs in the header's comments.
#include <array>
#include <cstddef>

namespace mfcalib::calib {

/// The names of an enum's values, in the order of the values (0, 1, ...).
template <std::size_t N>
using ChoiceNames = std::array<const char*, N>;

}  // namespace mfcalib::calib
