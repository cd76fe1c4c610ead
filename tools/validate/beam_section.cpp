#include "validate/beam_section.hpp"

#include <cstdio>
#include <sstream>

#include "mfcalib/core/capture.hpp"
#include "mfcalib/core/error.hpp"
#include "mfcalib/core/point_cloud_io.hpp"
#include "mfcalib/sim/scene.hpp"
#include "validate/beam_study.hpp"

namespace mfcalib::validate {

std::string beamSection(const ValidationPlan& plan, const RunnerOptions& options, const std::filesystem::path& out) {
  std::ostringstream md;
  md << "## Beam-bias study: inflation offset, measured vs predicted\n\n"
     << "Measured: for each inflation point (simulator label 1), the perpendicular angular distance between its "
        "central ray and the exact edge of the foreground it reports (the object, with any part at its range; bisection "
        "on ray casts) times its range. "
        "Predicted: the calibrator's beam model (`calib::predictedInflation`, model `"
     << calib::beamBiasModelName(options.pipeline.calibrator.beam.model)
     << "`) for the same range and outward direction, given the foreground and background as the footprint "
        "centred on the edge sees them (reflectivity x cos(incidence), range). The inflation points of an edge "
        "spread evenly over [0, e], so a bin compares twice their mean offset (the inflation width e) with the "
        "mean prediction; the "
     << BeamStudyOptions{}.quantile
     << " quantiles of both are shown for reference (they are not comparable: a prediction is a point value).\n\n";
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
        const BeamStudyResult r =
            measureInflation(cloud, caster, s.rig().T_world_lidar, beam, options.pipeline.calibrator.beam, {});
        md << "### " << scene << " (" << model << ")\n\n"
           << r.inflation_points << " inflation points, " << r.measured_points << " measured; worst bin |predicted/measured - 1| = "
           << r.worst_ratio_error << ".\n\n"
           << beamBinsMarkdown(r) << "\n";
        if (!r.bins.empty()) {
          const std::string png = "beam_" + scene + "_" + model + ".png";
          writeBeamPlot(out / png, r, "Inflation offset: " + scene + " (" + model + ")");
          md << "![inflation offset](" << png << ")\n\n";
        }
      } catch (const Error& e) {
        md << "### " << scene << " (" << model << ")\n\nnot measured: " << e.what() << "\n\n";
      }
    }
  }
  return md.str();
}

}  // namespace mfcalib::validate
