#pragma once
// Which verdict profile a run's captures call for, chosen from the captures themselves.
//
// A 30 s Livox accumulation has thousands of edge points in view and determines the pose to a few
// hundredths of a degree and millimetres: the default bounds. One 0.1 s sweep of a spinning LiDAR
// has a few hundred, most of them in trees and fences with nothing to match in the image, and
// determines the pose to about 0.5 deg / 10 cm, its forward or vertical translation more weakly
// than the rest (docs/real-data.md). The single-sweep profile changes the verdict, the run choice
// and how far the search may go:
//   fine.min_matches 40                                   (few points match in a sweep)
//   fine.max_jump_rotation_deg 15, fine.max_jump_translation_cm 30
//                                                         (a sweep's run wandered 3.8 deg / 26 cm
//                                                          to a pose it accepted under 30 / 60)
//   coarse.fallback_rotation_range_deg 0                  (no second, widened coarse search)
//   verdict.max_sigma_rotation_deg 0.25, verdict.max_sigma_translation_cm 5
//                                                         (half a sweep's within-target bound, a
//                                                          quarter of its false-accept bound; not
//                                                          when the configuration sets
//                                                          verdict.weak_sigma_translation_cm)
//   choice.ambiguity_rotation_deg 0.5, choice.ambiguity_translation_cm 10
//                                                         (runs that close are the spread, not rivals)
//   verdict.edge_bias.region_shift_px 1.5                 (a sweep's edges share its rings' coarse steps)
// It applies when every capture is a spinning LiDAR's (its LiDAR model is a spinning one, or its
// cloud has a ring field) and all of them together span at most `single_sweep_max_revolutions`
// revolutions: integration_time_s times the model's rotation rate, or, without an integration
// time, the cloud's points over the model's points per revolution. Anything else (a Livox, an
// unknown integration, several sweeps together) keeps the default bounds.
//
// The profile changes only options still at their defaults: a value the configuration sets wins.
// `verdict_profile.choice` forces either profile.
#include <string>
#include <vector>

#include "mfcalib/calib/common/options.hpp"
#include "mfcalib/calib/search/calibrator_options.hpp"
#include "mfcalib/core/capture.hpp"

namespace mfcalib::calib {

enum class VerdictProfile : int { kAuto = 0, kAccumulated = 1, kSingleSweep = 2 };
inline constexpr ChoiceNames<3> kVerdictProfileNames{"auto", "accumulated", "single_sweep"};
std::string verdictProfileName(VerdictProfile p);  ///< "auto", "accumulated", "single_sweep"

struct VerdictProfileOptions {
  VerdictProfile choice = VerdictProfile::kAuto;
  /// One sweep is one revolution; 1.5 leaves room for a sweep cut a little long, and two sweeps
  /// together already hold the translation better (docs/real-data.md: four give 0.28 cm 1-sigma).
  double single_sweep_max_revolutions = 1.5;
  void check() const;  ///< throws mfcalib::Error
  template <class V>
  void visit(V& v) {
    v.choice("choice", choice, kVerdictProfileNames,
             "auto: single_sweep for one sweep of a spinning LiDAR, else accumulated; or either forced");
    v.option("single_sweep_max_revolutions", single_sweep_max_revolutions, "revolutions",
             "auto: the captures together span at most this many revolutions of a spinning LiDAR for single_sweep");
  }
};

/// The profile a run uses and why.
struct VerdictProfileChoice {
  VerdictProfile profile = VerdictProfile::kAccumulated;  ///< never kAuto
  bool automatic = true;        ///< chosen from the captures (false: verdict_profile.choice forced it)
  double revolutions = -1.0;    ///< the captures' revolutions together (-1: not known)
  std::string reason;           ///< one sentence
};

/// `ring_field`: the name of the cloud's ring field (lidar_edges.spherical.image.ring_field).
VerdictProfileChoice chooseVerdictProfile(const std::vector<const Capture*>& captures,
                                          const VerdictProfileOptions& options, const std::string& ring_field);
VerdictProfileChoice chooseVerdictProfile(const std::vector<Capture>& captures, const VerdictProfileOptions& options,
                                          const std::string& ring_field);

/// The options a run under `profile` uses: the single-sweep profile's values (above) set in
/// `options` where they still hold the defaults; the accumulated profile changes nothing. The one
/// place `runPipeline` and the validation runner take a profile's options from.
void applyVerdictProfile(VerdictProfile profile, CalibratorOptions* options);

/// The single-sweep profile's values alone (applyVerdictProfile with kSingleSweep).
void applySingleSweepProfile(CalibratorOptions* options);

}  // namespace mfcalib::calib
