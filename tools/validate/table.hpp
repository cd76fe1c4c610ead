#pragma once
// The paper's Table 1 from trial records: rotation error (deg) / translation error (cm) per scene
// and on average, for each calibrator configuration, with the convergence rate.
#include <map>
#include <string>
#include <vector>

#include "validate/trial.hpp"

namespace mfcalib::validate {

struct CellStats {
  int runs = 0;
  int converged = 0;             ///< converged by the calibrator AND under the plan's error bounds
  double mean_rotation_deg = 0;  ///< over converged runs (NaN when none)
  double mean_translation_cm = 0;
  double max_rotation_deg = 0;   ///< over converged runs
  double max_translation_cm = 0;
  int ran = 0;                       ///< runs that produced an estimate (converged or not)
  double mean_all_rotation_deg = 0;  ///< over every run that ran: what a non-converged cell still achieved
  double mean_all_translation_cm = 0;
  double rate() const { return runs ? static_cast<double>(converged) / runs : 0.0; }
};

struct ErrorTable {
  std::vector<std::string> scenes;   ///< column order (first appearance in the records)
  std::vector<std::string> configs;  ///< row order
  std::map<std::pair<std::string, std::string>, CellStats> cells;  ///< (config, scene)
  std::map<std::string, CellStats> average;                          ///< per config, over all scenes' runs
  const CellStats* cell(const std::string& config, const std::string& scene) const;
};

/// Groups records (already filtered to one study) by (config, scene). `group_by` selects what the
/// columns are: "scene" (default), "perturbation" (basin sweep) or "integration" (time sweep).
ErrorTable makeTable(const std::vector<TrialRecord>& records, const std::string& group_by = "scene");

/// Markdown table: one row per configuration, cells "rot/trans" with the convergence rate.
std::string tableMarkdown(const ErrorTable& table);

}  // namespace mfcalib::validate
