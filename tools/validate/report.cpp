#include "validate/report.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <sstream>
#include <unordered_map>

#include "mfcalib/core/atomic_file.hpp"
#include "mfcalib/core/error.hpp"
#include "validate/plot.hpp"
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

// The paper's Fig. 8: converged extrinsics per axis, nominal part removed, one strip per scene.
void writeExtrinsicStrips(const fs::path& file, const std::vector<TrialRecord>& recs, const std::string& title) {
  std::vector<std::string> scenes;
  for (const auto& r : recs)
    if (std::find(scenes.begin(), scenes.end(), r.spec.scene) == scenes.end()) scenes.push_back(r.spec.scene);
  static const char* names[6] = {"rx [deg]", "ry [deg]", "rz [deg]", "tx [cm]", "ty [cm]", "tz [cm]"};
  std::vector<StripPanel> panels(6);
  for (int a = 0; a < 6; ++a) {
    panels[a].title = names[a];
    panels[a].values.assign(scenes.size(), {});
  }
  for (const auto& r : recs) {
    if (!r.converged) continue;
    const size_t s = std::find(scenes.begin(), scenes.end(), r.spec.scene) - scenes.begin();
    for (int a = 0; a < 6; ++a) panels[a].values[s].push_back(r.delta[a]);
  }
  writeStripPlots(file, scenes, panels, title);
}

void writeSweepPlot(const fs::path& file, const std::vector<TrialRecord>& recs, bool by_time, const std::string& title) {
  // One series per scene: mean final rotation error (converged runs) and convergence rate.
  std::map<std::string, std::map<double, std::pair<std::vector<double>, int>>> data;  // scene -> x -> (errors, runs)
  for (const auto& r : recs) {
    const double x = by_time ? r.spec.integration_s : r.spec.perturb_deg;
    auto& cell = data[r.spec.scene][x];
    ++cell.second;
    if (r.converged) cell.first.push_back(r.rotation_deg);
  }
  std::vector<PlotSeries> series;
  int k = 0;
  for (const auto& [scene, xs] : data) {
    PlotSeries s;
    s.name = scene;
    s.color = paletteColor(k++);
    for (const auto& [x, cell] : xs) {
      s.x.push_back(x);
      s.y.push_back(100.0 * cell.first.size() / std::max(1, cell.second));
    }
    series.push_back(s);
  }
  PlotOptions o;
  o.title = title;
  o.x_label = by_time ? "integration time [s]" : "initial rotation error [deg]";
  o.y_label = "converged [%]";
  o.y_min = 0;
  o.y_max = 105;
  o.log_x = by_time;
  writeLinePlot(file, series, o);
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

  std::ostringstream md;
  md << "# Validation report\n\n";
  md << "Command:\n\n```\n" << ctx.command << "\n```\n\n";
  md << "A run counts as converged when the calibrator reports convergence and its error is under " << plan.max_rotation_deg
     << " deg and " << plan.max_translation_cm << " cm. Initial guesses: ground truth perturbed by exactly the stated "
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
    if (std::string(st.id) == "table" || std::string(st.id) == "beam") {
      const std::string png = std::string("extrinsics_") + st.id + ".png";
      writeExtrinsicStrips(out / png, recs, std::string("Converged extrinsics minus ground truth (") + st.id + ")");
      summary.files.push_back(out / png);
      md << "![converged extrinsics per axis](" << png << ")\n\n";
    }
    if (std::string(st.id) == "basin" || std::string(st.id) == "time") {
      const std::string png = std::string(st.id) + ".png";
      writeSweepPlot(out / png, recs, std::string(st.id) == "time", st.title);
      summary.files.push_back(out / png);
      md << "![" << st.title << "](" << png << ")\n\n";
    }
  }
  md << ctx.extra_markdown;
  md << "\n## Configuration\n\n```\n" << ctx.configuration << "\n```\n";
  write("report.md", md.str());
  return summary;
}

}  // namespace mfcalib::validate
