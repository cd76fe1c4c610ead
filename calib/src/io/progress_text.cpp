// One line per progress event (see progress_text.hpp).
#include "mfcalib/calib/io/progress_text.hpp"

#include <cmath>
#include <iomanip>
#include <sstream>

namespace mfcalib::calib {

namespace {

using namespace progress;

std::string fractions(const MatchFractions& m) {
  static const char* const kShort[3] = {"dc", "dd", "int"};
  std::ostringstream s;
  s.precision(3);
  s << "matched fraction " << m.all << " (";
  for (int t = 0; t < 3; ++t) s << (t ? ", " : "") << kShort[t] << " " << m.per_type[static_cast<std::size_t>(t)];
  s << ")";
  return s.str();
}

std::string runSummary(const RunFinished& e) {
  return e.failed ? e.failure : std::to_string(e.rounds) + " rounds, " + fractions(e.matched);
}

struct Describe {
  std::ostringstream s;
  Describe() { s.precision(3); }
  void operator()(const VerdictProfileChosen& e) {
    s << "verdict profile: " << e.profile << (e.automatic ? " (from the captures: " : " (") << e.reason << ")";
  }
  void operator()(const CaptureStarted& e) { s << "capture " << e.capture; }
  void operator()(const LidarEdgesFound& e) {
    s.precision(6);
    s << "LiDAR edges: " << e.total << " (depth-continuous " << e.per_type[0] << ", depth-discontinuous " << e.per_type[1]
      << ", intensity " << e.per_type[2] << ") from " << e.cloud_points << " points in " << e.seconds << " s";
  }
  void operator()(const LidarImageBuilt& e) {
    s << "LiDAR image: " << e.grid << " grid " << e.width << "x" << e.height
      << (e.rings_estimated ? " (rings estimated from elevation bands: the cloud has no ring field)" : "");
    if (e.compensation)
      s << (e.ground_found ? "; ground plane under " + std::to_string(static_cast<int>(std::lround(100.0 * e.ground_inlier_fraction))) +
                                 "% of the pixels, its intensities divided by cos(incidence)"
                           : std::string("; no ground plane found: intensities used as measured"));
  }
  void operator()(const PlanePairsJudged& e) {
    s.precision(6);
    s << "plane pairs: " << e.pairs << " in the angle range, " << e.curved
      << " dropped by the flatness test (a plane curved, or narrower than " << 100.0 * e.min_width_m
      << " cm beyond the beam's mixing band), " << e.edge_on << " with a face seen edge-on (spanning under "
      << e.min_apparent_width_deg << " deg), " << e.unrefitted
      << (e.unrefitted_dropped ? " dropped with a plane too narrow to refit beyond the beam's mixing band"
                               : " with a plane too narrow to refit beyond the beam's mixing band (kept unrefitted)");
  }
  void operator()(const ImageEdgesFound& e) {
    s.precision(6);
    s << "image edges: " << e.pixels << " pixels (" << e.kept_components << " of " << e.components
      << " components kept; noise " << e.noise_sigma << " grey levels, Canny " << e.canny_low << "/" << e.canny_high << ") in "
      << e.seconds << " s";
  }
  void operator()(const PointsSelected& e) {
    s << "edge points used: " << e.used << " (depth-continuous " << e.per_type[0] << ", depth-discontinuous " << e.per_type[1]
      << ", intensity " << e.per_type[2] << ")" << (e.beam_correction ? ", beam correction on" : ", beam correction off");
  }
  void operator()(const CoarseFinished& e) {
    s << "coarse stage: score " << e.initial_score_px << " -> " << e.final_score_px << " px (" << e.evaluations << " evaluations, "
      << e.points << " points), moved " << e.moved_deg << " deg / " << e.moved_cm << " cm";
  }
  void operator()(const RoundFinished& e) {
    if (!e.run.empty()) s << e.run << ": ";
    s << "round " << e.round << ": " << e.matches << " matches within " << e.max_distance_px << " px, cost " << e.initial_cost
      << " -> " << e.final_cost << ", moved " << e.moved_deg << " deg / " << e.moved_cm << " cm";
  }
  void operator()(const RunFinished& e) {
    switch (e.kind) {
      case RunFinished::Kind::kStart: s << "start " << e.index << ": " << runSummary(e); break;
      case RunFinished::Kind::kProbe:
        s << "probe " << e.index << " (" << e.start_offset_deg << " deg / " << e.start_offset_cm << " cm off the best): " << runSummary(e);
        break;
      case RunFinished::Kind::kHypothesis:
        s << "hypothesis " << e.round << "." << e.index << " (" << e.start_offset_deg << " deg about camera " << e.axis
          << "): " << runSummary(e) << ", ends " << e.end_offset_deg << " deg / " << e.end_offset_cm << " cm off the best";
        if (!e.failed) s << ", paired z " << e.paired_z << (e.better ? " (better)" : "");
        break;
    }
  }
  void operator()(const RefineStarted& e) {
    s << "refining with the " << e.held_back << " intensity edges the ground compensation revealed";
  }
  void operator()(const RefineKept& e) { s << "refine: " << e.failure << "; the pose without those edges stands"; }
  void operator()(const SearchRepeated& e) {
    s << "not converged without the " << e.held_back << " ground-compensation intensity edges (" << e.failure
      << "): searching again with them";
  }
  void operator()(const SecondSearchFailed& e) { s << "with them: " << e.why; }
  void operator()(const WideSearchStarted& e) {
    s << (e.accepted ? "accepted, but " : "refused (") << e.reason << (e.accepted ? "" : ")")
      << ": searching again with the coarse stage widened to +-" << e.rotation_range_deg << " deg / "
      << 100.0 * e.max_translation_m << " cm" << (e.accepted ? " to compare" : "");
  }
  void operator()(const WideSearchCompared& e) {
    s << std::fixed << std::setprecision(3) << "widened: ";
    if (e.fitted)
      s << "its pose lies " << e.apart_deg << " deg / " << std::setprecision(2) << e.apart_cm
        << " cm from the accepted one and matches " << std::setprecision(1) << 100.0 * e.second_fraction
        << "% of the edge points against " << 100.0 * e.first_fraction << "%, not clearly better";
    else
      s << "it ends at the accepted pose (" << e.apart_deg << " deg / " << std::setprecision(2) << e.apart_cm << " cm apart)";
    s << "; the accepted result stands";
  }
  void operator()(const WideSearchFailed& e) {
    s << "widened: " << e.why << (e.first_accepted ? "; the accepted result stands" : "");
  }
};

}  // namespace

std::string describe(const ProgressEvent& event) {
  Describe d;
  std::visit(d, event);
  return d.s.str();
}

ProgressFn progressLines(std::function<void(const std::string&)> sink) {
  return [sink = std::move(sink)](const ProgressEvent& e) { sink(describe(e)); };
}

}  // namespace mfcalib::calib
