#include "validate/beam_section.hpp"

#include <cstdio>
#include <map>
#include <memory>
#include <sstream>

#include "mfcalib/core/atomic_file.hpp"
#include "mfcalib/core/capture.hpp"
#include "mfcalib/core/error.hpp"
#include "mfcalib/core/point_cloud_io.hpp"
#include "mfcalib/sim/scene.hpp"
#include "validate/beam_study.hpp"

namespace mfcalib::validate {

std::string beamSection(const ValidationPlan& plan, const RunnerOptions& options, const std::filesystem::path& out,
                        std::vector<FigureSpec>* figures) {
  std::ostringstream md;
  md << "## Beam-bias study: inflation offset, measured vs predicted\n\n"
     << "Measured: for each inflation point (simulator label 1), the perpendicular angular distance between its "
        "central ray and the exact edge of the foreground it reports (the object, with any part at its range; bisection "
        "on ray casts) times its range. "
        "Predicted: the calibrator's beam model (`calib::predictedInflation`, model `"
     << calib::beamBiasModelName(options.pipeline.calibrator.beam.model)
     << "`) for the same range and outward direction, given the foreground's echo and the strongest background echo "
        "as the footprint centred on the edge sees them (waveform peaks of reflectivity x cos(incidence) / range^2, "
        "sky counted in the background's share; beam_surfaces.hpp). Points beyond corners and bar ends, where the "
        "edge is not straight within the footprint, are counted apart and not binned. The inflation points of an edge "
        "spread over [0, e] as the scan's pulses do; each is weighted by the inverse of the scan pattern's pulse "
        "density at its direction (in a window "
     << 2.0 * PulseDensityOptions{}.half_across_deg
     << " deg wide across its edge: the rosette is not even at that scale), so a bin compares twice their weighted mean offset (the inflation width e) with the weighted "
        "mean prediction; the "
     << BeamStudyOptions{}.quantile
     << " quantiles of both are shown for reference (they are not comparable: a prediction is a point value).\n\n";
  // The pulses that made each model's captures (ensureCapture simulates from the first pulse), to
  // weight the points by the pattern's density: the same for every scene, so built once per model.
  std::map<std::string, std::unique_ptr<PulseDensity>> densities;
  const auto densityOf = [&](const std::string& model) -> const PulseDensity& {
    auto& d = densities[model];
    if (!d) {
      const auto pattern = sim::ScanPattern::create(lidarModel(model));
      d = std::make_unique<PulseDensity>(*pattern, 0, pattern->pulseCount(plan.integration_s));
    }
    return *d;
  };
  for (const auto& scene : plan.scenes) {
    const auto file = resolveScene(scene, options.scenes_dir);
    if (file.empty()) continue;  // a real capture has no labels
    for (const auto& model : plan.lidar_models) {
      try {
        const auto dir = ensureCapture(scene, model, plan.integration_s, options);
        const CaptureManifest m = readCaptureManifest(dir);
        const PointCloud cloud = readPointCloud(m.resolve(m.cloud));
        const sim::Scene s = sim::Scene::load(file);
        const sim::SceneRayCaster caster(s);
        const BeamModel beam = options.pipeline.calibrator.beam.beam.value_or(lidarModel(model).beam);
        BeamStudyOptions study;
        study.pulse_width_ns = lidarModel(model).pulse_width_ns;
        const BeamStudyResult r = measureInflation(cloud, caster, s.rig().T_world_lidar, beam,
                                                   options.pipeline.calibrator.beam, study, &densityOf(model));
        md << "### " << scene << " (" << model << ")\n\n"
           << r.inflation_points << " inflation points, " << r.measured_points << " measured on straight edges, "
           << r.corner_points << " at corners (not binned); worst bin |predicted/measured - 1| = "
           << r.worst_ratio_error << "; over the " << r.large_bins << " bins of " << study.large_bin_points
           << " points or more " << r.worst_large_ratio_error << ", " << r.large_bins_on_target << " of them within "
           << 100.0 * study.target_ratio_error << "%.\n\n"
           << beamBinsMarkdown(r) << "\n";
        if (!r.bins.empty()) {
          FigureSpec f;
          f.kind = "beam";
          f.title = "Inflation offset: " + scene + " (" + model + ")";
          f.data = "beam_bins_" + scene + "_" + model + ".csv";
          f.output = "beam_" + scene + "_" + model + ".png";
          writeTextAtomic(out / f.data, beamBinsCsv(r));
          figures->push_back(f);
          md << "![inflation offset](" << f.output << ")\n\n";
          const std::string csv = "beam_samples_" + scene + "_" + model + ".csv";
          writeTextAtomic(out / csv, beamSamplesCsv(r, s.objectNames()));
          md << "Per-sample offsets: [" << csv << "](" << csv << ").\n\n";
        }
      } catch (const Error& e) {
        md << "### " << scene << " (" << model << ")\n\nnot measured: " << e.what() << "\n\n";
      }
    }
  }
  return md.str();
}

}  // namespace mfcalib::validate
