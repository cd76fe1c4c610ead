#include "validate/report.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <sstream>
#include <unordered_map>

#include "mfcalib/core/atomic_file.hpp"
#include "mfcalib/core/error.hpp"
#include "validate/population_report.hpp"
#include "validate/table.hpp"

namespace mfcalib::validate {

namespace fs = std::filesystem;

std::vector<TrialRecord> orderLikePlan(const std::vector<TrialRecord>& records, const ValidationPlan& plan) {
  const auto specs = expandPlan(plan);
  std::unordered_map<std::string, size_t> position;
  for (size_t i = 0; i < specs.size(); ++i) position[specs[i].key()] = i;
  std::vector<std::pair<size_t, const TrialRecord*>> keyed;
  std::vector<bool> seen(specs.size(), false);
  for (const auto& r : records) {
    const auto it = position.find(r.spec.key());
    if (it == position.end()) throw Error("trial '" + r.spec.key() + "' is not part of this validation plan");
    if (seen[it->second]) throw Error("trial '" + r.spec.key() + "' appears twice (overlapping shards?)");
    seen[it->second] = true;
    keyed.emplace_back(it->second, &r);
  }
  std::sort(keyed.begin(), keyed.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  std::vector<TrialRecord> out;
  for (const auto& [pos, r] : keyed) out.push_back(*r);
  return out;
}

namespace {

std::vector<TrialRecord> ofStudy(const std::vector<TrialRecord>& records, const std::string& study) {
  std::vector<TrialRecord> out;
  for (const auto& r : records)
    if (r.spec.study == study) out.push_back(r);
  return out;
}

// Lines of `md` that show `png` (Markdown image links), removed when it could not be drawn.
std::string withoutFigure(const std::string& md, const std::string& png) {
  std::istringstream in(md);
  std::string out, line;
  while (std::getline(in, line))
    if (line.find("](" + png + ")") == std::string::npos) out += line + "\n";
  return out;
}

}  // namespace

ReportSummary writeReport(const fs::path& out, const std::vector<TrialRecord>& records, const ValidationPlan& plan,
                          const ReportContext& ctx) {
  ReportSummary summary;
  summary.trials = static_cast<int>(records.size());
  std::string csv = csvHeader(), jsonl;
  for (const auto& r : records) {
    csv += toCsvRow(r);
    jsonl += toJsonLine(r);
    summary.ran += r.ran;
    summary.converged += r.converged;
  }
  auto write = [&](const fs::path& name, const std::string& text) {
    writeTextAtomic(out / name, text);
    summary.files.push_back(out / name);
  };
  write("trials.csv", csv);
  write("trials.jsonl", jsonl);

  std::vector<FigureSpec> figures;
  const std::string header = "# Validation report\n\nCommand:\n\n```\n" + ctx.command + "\n```\n\n";
  std::ostringstream md;
  md << "A run counts as converged when the calibrator reports convergence and its error is under ";
  if (plan.scenes.empty()) md << "its LiDAR model's bound (the population section)";
  else md << plan.max_rotation_deg << " deg and " << plan.max_translation_cm << " cm";
  if (!plan.scenes.empty() && plan.population.active()) md << " (population members: their LiDAR model's bound)";
  md << ". Initial guesses: ground truth perturbed by exactly the stated "
     << "rotation about a uniformly random axis and translation in a uniformly random direction.\n\n";
  md << summary.trials << " trials, " << summary.ran << " ran, " << summary.converged << " converged.\n\n";

  struct StudyInfo {
    const char* id;
    const char* title;
    const char* group_by;
  };
  const StudyInfo studies[] = {{"table", "Accuracy per scene (Table 1)", "scene"},
                               {"ablation", "Edge-type ablation", "scene"},
                               {"beam", "Beam correction on vs off", "scene"},
                               {"basin", "Convergence basin (initial perturbation sweep)", "perturbation"},
                               {"time", "Integration-time sweep", "integration"}};
  for (const auto& st : studies) {
    const auto recs = ofStudy(records, st.id);
    if (recs.empty()) continue;
    const std::string table = tableMarkdown(makeTable(recs, st.group_by));
    write(std::string("table_") + st.id + ".md", table);
    md << "## " << st.title << "\n\n" << table << "\n";
    // The paper's Fig. 8 (converged extrinsics per axis and scene, with the mean's 95% interval),
    // and the sweeps' convergence rates with their binomial intervals.
    FigureSpec f;
    f.data = "trials.csv";
    f.study = st.id;
    if (std::string(st.id) == "table" || std::string(st.id) == "beam") {
      f.kind = "extrinsics";
      f.title = std::string("Converged extrinsics minus ground truth (") + st.id + ")";
      f.output = std::string("extrinsics_") + st.id + ".png";
      md << "![converged extrinsics per axis](" << f.output << ")\n\n";
    } else if (std::string(st.id) == "basin" || std::string(st.id) == "time") {
      f.kind = "sweep";
      f.title = st.title;
      f.output = std::string(st.id) + ".png";
      f.x = std::string(st.id) == "time" ? "integration_s" : "perturb_deg";
      f.log_x = std::string(st.id) == "time";
      md << "![" << st.title << "](" << f.output << ")\n\n";
    }
    if (!f.kind.empty()) figures.push_back(f);
  }
  if (plan.population.active()) {
    const PopulationSummary ps = summarizePopulation(records, plan);
    const std::string pmd = populationMarkdown(ps);
    write("population.md", pmd);
    write("population.json", populationJson(ps));
    write("population.csv", populationCsv(ps));
    md << pmd << "\n";
  }
  figures.insert(figures.end(), ctx.extra_figures.begin(), ctx.extra_figures.end());
  std::string body = md.str(), extra = ctx.extra_markdown, note;
  const FigureOutcome drawn = drawFigures(out, figures, ctx.plotter);
  if (!figures.empty()) summary.files.push_back(out / "figures.json");
  summary.figures_drawn = drawn.drawn;
  summary.figures_note = drawn.message;
  summary.files.insert(summary.files.end(), drawn.files.begin(), drawn.files.end());
  if (!drawn.drawn) {
    for (const auto& f : figures) {
      body = withoutFigure(body, f.output);
      extra = withoutFigure(extra, f.output);
    }
    note = "Figures not drawn: " + drawn.message + ". Their data are in this folder; `python3 tools/python/mfcalib/plots.py " +
           "figures.json` draws them.\n\n";
  }
  write("report.md", header + note + body + extra + "\n## Configuration\n\n```\n" + ctx.configuration + "\n```\n");
  return summary;
}

}  // namespace mfcalib::validate
