#pragma once
// The report of a population run (population.hpp): per scene kind and per LiDAR model, the runs,
// the converged rate with its exact 95 % interval, the accuracy-target rate, the error quantiles of
// the accepted runs with distribution-free intervals (stats.hpp), the false accepts (accepted beyond
// the model's bound) each with the command that reproduces it, and the coverage of the reported
// 1-sigma (accepted runs within 2 sigma on every axis). Written as population.md, population.json
// and population.csv beside the validation report.
#include <string>
#include <vector>

#include "validate/plan.hpp"
#include "validate/stats.hpp"
#include "validate/trial.hpp"

namespace mfcalib::validate {

struct PopulationGroup {
  std::string name;             ///< the kind, the LiDAR model, or "all"
  int members = 0;              ///< distinct member seeds
  int runs = 0, ran = 0;
  int accepted = 0;             ///< the calibrator said converged
  int converged = 0;            ///< accepted and under the model's false-accept bound
  int within_target = 0;        ///< accepted and under the model's accuracy target
  int false_accepts = 0;        ///< accepted beyond the bound
  Interval converged_ci, target_ci;
  // Errors of the accepted runs (false accepts included: they are what a user would get).
  QuantileEstimate rotation_median, rotation_p95, translation_median, translation_p95;
  double rotation_max_deg = 0, translation_max_cm = 0;
  int covered = 0;              ///< accepted runs within 2 reported sigma on every axis
  Interval coverage_ci;
};

struct FalseAccept {
  TrialRecord record;
  std::string command;  ///< reproduces the member's trials (reproduceCommand)
};

struct PopulationSummary {
  int members = 0, starts_per_member = 0;
  std::string seed_set;     ///< "tuning" or "evaluation"
  std::string seed_source;  ///< PopulationPlan::seedSource
  double perturb_deg = 0, perturb_cm = 0;
  ErrorBounds livox_bound, spinning_bound, livox_target, spinning_target;
  PopulationGroup all;
  std::vector<PopulationGroup> by_kind, by_model;  ///< sorted by name
  std::vector<FalseAccept> false_accepts;          ///< in plan order
};

/// Whether an accepted run's error is within `k` reported sigma on every axis (a zero sigma covers
/// only a zero error).
bool withinSigma(const TrialRecord& r, double k);

/// Summarizes the population trials of `records` (other studies are ignored). Each false accept's
/// command gets the run's own flags: planReproduceFlags and the population's sim_flags.
PopulationSummary summarizePopulation(const std::vector<TrialRecord>& records, const ValidationPlan& plan);

std::string populationMarkdown(const PopulationSummary& s);
std::string populationJson(const PopulationSummary& s);
std::string populationCsv(const PopulationSummary& s);

/// The flags of `plan` that a member's reproduction needs beside the population's options: starts,
/// perturbation, perturbation seed, configurations and the simulation's flags (sim_flags).
std::string planReproduceFlags(const ValidationPlan& plan);

}  // namespace mfcalib::validate
