#include "validate/table.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

namespace mfcalib::validate {

namespace {

std::string columnOf(const TrialRecord& r, const std::string& group_by) {
  char buf[64];
  if (group_by == "perturbation") {
    std::snprintf(buf, sizeof(buf), "%g deg / %g cm", r.spec.perturb_deg, r.spec.perturb_cm);
    return buf;
  }
  if (group_by == "integration") {
    std::snprintf(buf, sizeof(buf), "%g s", r.spec.integration_s);
    return buf;
  }
  return r.spec.scene;
}

void add(CellStats& c, const TrialRecord& r) {
  ++c.runs;
  if (r.ran) {
    ++c.ran;
    c.mean_all_rotation_deg += (r.rotation_deg - c.mean_all_rotation_deg) / c.ran;
    c.mean_all_translation_cm += (r.translation_cm - c.mean_all_translation_cm) / c.ran;
  }
  if (!r.converged) return;
  // Running means keep the result independent of the grouping order.
  ++c.converged;
  c.mean_rotation_deg += (r.rotation_deg - c.mean_rotation_deg) / c.converged;
  c.mean_translation_cm += (r.translation_cm - c.mean_translation_cm) / c.converged;
  c.max_rotation_deg = std::max(c.max_rotation_deg, r.rotation_deg);
  c.max_translation_cm = std::max(c.max_translation_cm, r.translation_cm);
}

std::string formatCell(const CellStats* c) {
  if (!c || c->runs == 0) return "";
  char buf[96];
  if (c->converged == 0) {
    if (c->ran > 0)
      std::snprintf(buf, sizeof(buf), "failed (0/%d; all runs %.3f/%.2f)", c->runs, c->mean_all_rotation_deg,
                    c->mean_all_translation_cm);
    else
      std::snprintf(buf, sizeof(buf), "failed (0/%d)", c->runs);
  } else if (c->converged == c->runs) {
    std::snprintf(buf, sizeof(buf), "%.3f/%.2f", c->mean_rotation_deg, c->mean_translation_cm);
  } else {
    std::snprintf(buf, sizeof(buf), "%.3f/%.2f (%d/%d)", c->mean_rotation_deg, c->mean_translation_cm, c->converged,
                  c->runs);
  }
  return buf;
}

}  // namespace

const CellStats* ErrorTable::cell(const std::string& config, const std::string& scene) const {
  const auto it = cells.find({config, scene});
  return it == cells.end() ? nullptr : &it->second;
}

ErrorTable makeTable(const std::vector<TrialRecord>& records, const std::string& group_by) {
  ErrorTable t;
  for (const auto& r : records) {
    const std::string col = columnOf(r, group_by);
    if (std::find(t.scenes.begin(), t.scenes.end(), col) == t.scenes.end()) t.scenes.push_back(col);
    if (std::find(t.configs.begin(), t.configs.end(), r.spec.config) == t.configs.end())
      t.configs.push_back(r.spec.config);
    add(t.cells[{r.spec.config, col}], r);
    add(t.average[r.spec.config], r);
  }
  return t;
}

std::string tableMarkdown(const ErrorTable& t) {
  std::ostringstream os;
  os << "| configuration |";
  for (const auto& s : t.scenes) os << ' ' << s << " |";
  os << " average |\n|---|";
  for (size_t i = 0; i <= t.scenes.size(); ++i) os << "---|";
  os << '\n';
  for (const auto& c : t.configs) {
    os << "| " << c << " |";
    for (const auto& s : t.scenes) os << ' ' << formatCell(t.cell(c, s)) << " |";
    const auto it = t.average.find(c);
    os << ' ' << formatCell(it == t.average.end() ? nullptr : &it->second) << " |\n";
  }
  os << "\nCells: mean rotation error (deg) / mean translation error (cm) over converged runs; "
        "(k/n) = converged runs when not all converged; 'all runs' = mean error over every run of a cell "
        "where none converged.\n";
  return os.str();
}

}  // namespace mfcalib::validate
