#pragma once
// The beam-bias study's section of the validation report: for every simulated capture of the plan,
// the inflation offset measured from the simulator's labels against the calibrator's prediction
// (beam_study.hpp), as a table and a plot per scene.
#include <filesystem>
#include <string>
#include <vector>

#include "validate/figures.hpp"
#include "validate/plan.hpp"
#include "validate/runner.hpp"

namespace mfcalib::validate {

/// Writes OUT/beam_bins_<scene>_<model>.csv and beam_samples_<scene>_<model>.csv, adds the figure
/// of each (OUT/beam_<scene>_<model>.png, drawn with the report's) to `figures`, and returns the
/// Markdown section. Captures come from the cache.
std::string beamSection(const ValidationPlan& plan, const RunnerOptions& options, const std::filesystem::path& out,
                        std::vector<FigureSpec>* figures);

}  // namespace mfcalib::validate
