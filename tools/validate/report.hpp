#pragma once
// Writes a validation run's output folder from its trial records:
//   trials.csv, trials.jsonl       every trial, for re-plotting
//   table_<study>.md               Table-1-style tables (one per study present)
//   extrinsics_<study>.png         distribution of converged extrinsics per axis (the paper's Fig. 8)
//   basin.png, time.png            sweeps, when present
//   figures.json                   what the figures are drawn from (figures.hpp: matplotlib)
//   population.md/.json/.csv       a population run's per-kind and per-model report (population_report.hpp)
//   report.md                      all of the above, with the command, versions and configuration
#include <filesystem>
#include <string>
#include <vector>

#include "validate/figures.hpp"
#include "validate/plan.hpp"
#include "validate/trial.hpp"

namespace mfcalib::validate {

struct ReportContext {
  std::string command;        ///< the exact command line that produced the run
  std::string configuration;  ///< effective configuration (JSON or YAML text)
  std::string extra_markdown; ///< appended sections (e.g. the beam study)
  /// Figures those sections show (drawn with the report's own; a line of extra_markdown that shows
  /// one that could not be drawn is left out).
  std::vector<FigureSpec> extra_figures;
  PlotterOptions plotter = PlotterOptions::fromEnvironment();
};

struct ReportSummary {
  int trials = 0, ran = 0, converged = 0;
  std::vector<std::filesystem::path> files;  ///< written
  bool figures_drawn = true;
  std::string figures_note;  ///< why the figures are missing, when they are
};

ReportSummary writeReport(const std::filesystem::path& out_dir, const std::vector<TrialRecord>& records,
                          const ValidationPlan& plan, const ReportContext& context);

/// Sorts records into plan order (by TrialSpec::key position in expandPlan) so merged shards and
/// single runs produce identical files. Throws when a record is not part of the plan or is duplicated.
std::vector<TrialRecord> orderLikePlan(const std::vector<TrialRecord>& records, const ValidationPlan& plan);

}  // namespace mfcalib::validate
