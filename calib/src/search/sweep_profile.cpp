// The verdict profile from the captures (sweep_profile.hpp).
#include "mfcalib/calib/search/sweep_profile.hpp"

#include <cmath>
#include <cstdio>

#include "mfcalib/core/error.hpp"
#include "mfcalib/core/lidar_model.hpp"

namespace mfcalib::calib {

namespace {

std::string fmt(const char* f, double v) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), f, v);
  return buf;
}

// A spinning LiDAR without a rate in the model table (no model, or a custom beam) is taken to turn
// at 10 Hz, the usual rate: a faster one makes the estimate too high, which keeps the default bounds.
constexpr double kUsualRotationHz = 10.0;

struct SweepOf {
  bool spinning = false;
  double revolutions = -1.0;  // -1: unknown
  std::string why;            // how it was judged
};

SweepOf judgeCapture(const Capture& c, const std::string& ring_field) {
  SweepOf s;
  const std::string& name = c.manifest.lidar_model;
  const LidarModel* model = nullptr;
  if (!name.empty() && name != "custom") {
    try {
      model = &lidarModel(name);
    } catch (const Error&) {
      model = nullptr;  // loadCapture has refused unknown names already; stay on the safe side
    }
  }
  const bool has_rings = c.cloud.field(ring_field) != nullptr;
  if (model && model->kind != LidarModel::Kind::kSpinning) {
    s.why = "its LiDAR (" + name + ") is not a spinning one";
    return s;
  }
  if (!model && !has_rings) {
    s.why = "neither its LiDAR model (" + (name.empty() ? std::string("none") : name) + ") nor its cloud (no '" +
            ring_field + "' field) says it is a spinning LiDAR";
    return s;
  }
  s.spinning = true;
  const double hz = model ? model->rotation_hz : kUsualRotationHz;
  const std::string who = model ? name : "a spinning LiDAR (a '" + ring_field + "' field)";
  if (c.manifest.integration_time_s) {
    s.revolutions = *c.manifest.integration_time_s * hz;
    s.why = who + ", " + fmt("%g", *c.manifest.integration_time_s) + " s at " + fmt("%g", hz) + " Hz" +
            (model ? "" : " (the usual rate)") + " = " + fmt("%.2f", s.revolutions) + " revolutions";
  } else if (model && model->points_per_second > 0.0) {
    const double per_revolution = model->points_per_second / hz;
    s.revolutions = static_cast<double>(c.points_in_file) / per_revolution;
    s.why = who + ", no integration time: " + std::to_string(c.points_in_file) + " points over its " +
            fmt("%.0f", per_revolution) + " per revolution = " + fmt("%.2f", s.revolutions) + " revolutions";
  } else {
    s.why = who + " whose integration time is not known (integration_time_s in capture.yaml)";
  }
  return s;
}

}  // namespace

std::string verdictProfileName(VerdictProfile p) { return kVerdictProfileNames[static_cast<std::size_t>(p)]; }

void VerdictProfileOptions::check() const {
  if (static_cast<int>(choice) < 0 || static_cast<int>(choice) > 2)
    throw Error("VerdictProfileOptions", "choice is not auto, accumulated or single_sweep");
  if (!(single_sweep_max_revolutions > 0.0 && std::isfinite(single_sweep_max_revolutions)))
    throw Error("VerdictProfileOptions", "single_sweep_max_revolutions must be > 0");
}

VerdictProfileChoice chooseVerdictProfile(const std::vector<Capture>& captures, const VerdictProfileOptions& o,
                                          const std::string& ring_field) {
  std::vector<const Capture*> of;
  of.reserve(captures.size());
  for (const Capture& c : captures) of.push_back(&c);
  return chooseVerdictProfile(of, o, ring_field);
}

VerdictProfileChoice chooseVerdictProfile(const std::vector<const Capture*>& captures, const VerdictProfileOptions& o,
                                          const std::string& ring_field) {
  o.check();
  VerdictProfileChoice out;
  double total = 0.0;
  bool known = true, all_spinning = true;
  std::string first_why, not_single;
  for (const Capture* capture : captures) {
    const Capture& c = *capture;
    const SweepOf s = judgeCapture(c, ring_field);
    const std::string who = c.manifest.dir.filename().empty() ? c.manifest.dir.parent_path().filename().string()
                                                              : c.manifest.dir.filename().string();
    if (first_why.empty()) first_why = who + ": " + s.why;
    if (!s.spinning) {
      all_spinning = false;
      if (not_single.empty()) not_single = who + ": " + s.why;
    } else if (s.revolutions < 0.0) {
      known = false;
      if (not_single.empty()) not_single = who + ": " + s.why;
    } else {
      total += s.revolutions;
    }
  }
  out.revolutions = all_spinning && known ? total : -1.0;
  if (o.choice != VerdictProfile::kAuto) {
    out.profile = o.choice;
    out.automatic = false;
    out.reason = "verdict_profile.choice says " + verdictProfileName(o.choice);
    return out;
  }
  if (captures.empty()) {
    out.reason = "no capture";
  } else if (!not_single.empty()) {
    out.reason = not_single;
  } else if (total > o.single_sweep_max_revolutions) {
    out.reason = (captures.size() > 1 ? std::to_string(captures.size()) + " captures together span " + fmt("%.2f", total) +
                                            " revolutions"
                                      : first_why) +
                 ", more than " + fmt("%g", o.single_sweep_max_revolutions);
  } else {
    out.profile = VerdictProfile::kSingleSweep;
    out.reason = captures.size() == 1 ? first_why
                                      : std::to_string(captures.size()) + " captures of a spinning LiDAR, " +
                                            fmt("%.2f", total) + " revolutions together";
  }
  return out;
}

void applyVerdictProfile(VerdictProfile profile, CalibratorOptions* o) {
  if (profile == VerdictProfile::kSingleSweep) applySingleSweepProfile(o);
}

void applySingleSweepProfile(CalibratorOptions* o) {
  const CalibratorOptions d;
  if (o->fine.min_matches == d.fine.min_matches) o->fine.min_matches = 40;
  // A sweep's weak constraints let a run wander far and still report a small 1-sigma (a fresh
  // evaluation population: a 64-ring office sweep accepted 3.75 deg / 26.1 cm off under 30 deg /
  // 60 cm bounds, cut off under these).
  if (o->fine.max_jump_rotation_deg == d.fine.max_jump_rotation_deg) o->fine.max_jump_rotation_deg = 15.0;
  if (o->fine.max_jump_translation_cm == d.fine.max_jump_translation_cm) o->fine.max_jump_translation_cm = 30.0;
  // Nor a second, widened coarse search (its translation cap would pass the bounds above).
  if (o->coarse.fallback_rotation_range_deg == d.coarse.fallback_rotation_range_deg) o->coarse.fallback_rotation_range_deg = 0.0;
  // A sweep is judged against its own bounds: within target at 0.5 deg / 10 cm, a false accept
  // beyond 1 deg / 20 cm, so a 1-sigma up to half the former (2 sigma within target). The default
  // bounds asked 0.1 deg / 1 cm of one sweep and refused sweeps 0.1 deg / 0.5 cm off; a fifth of
  // the false-accept bound (0.2 deg / 4 cm) refused sweeps the quarter accepts within target, with
  // no false accept from either start on the populations (docs/validation.md, "Single sweeps").
  // A weak bound the configuration sets keeps the default bounds it was set against.
  const bool weak_set = o->verdict.weak_sigma_translation_cm != d.verdict.weak_sigma_translation_cm;
  if (!weak_set && o->verdict.max_sigma_rotation_deg == d.verdict.max_sigma_rotation_deg) o->verdict.max_sigma_rotation_deg = 0.25;
  if (!weak_set && o->verdict.max_sigma_translation_cm == d.verdict.max_sigma_translation_cm) o->verdict.max_sigma_translation_cm = 5.0;
  // One sweep samples an edge only where a ring crosses it: a structure's edge points share the
  // rings' coarse vertical steps (development populations: within 2 sigma on every axis 6 of 10
  // accepted sweeps at 0.8 px, 10 of 10 at 1 px with the largest at 2.0 sigma, at 1.5 px 1.6).
  if (o->verdict.edge_bias.region_shift_px == d.verdict.edge_bias.region_shift_px) o->verdict.edge_bias.region_shift_px = 1.5;
  if (o->choice.ambiguity_rotation_deg == d.choice.ambiguity_rotation_deg) o->choice.ambiguity_rotation_deg = 0.5;
  if (o->choice.ambiguity_translation_cm == d.choice.ambiguity_translation_cm) o->choice.ambiguity_translation_cm = 10.0;
}

}  // namespace mfcalib::calib
