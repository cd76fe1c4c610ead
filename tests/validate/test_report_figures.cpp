// The report's figures come from matplotlib (tools/python/mfcalib/plots.py); without it the report
// is written all the same and says why it has no figures.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "mfcalib/core/atomic_file.hpp"
#include "mfcalib/core/image_io.hpp"
#include "validate/report.hpp"

using namespace mfcalib;
using namespace mfcalib::validate;
namespace fs = std::filesystem;

namespace {

fs::path freshDir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("mfcalib_report_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

// A plan with the main table and the basin sweep, and a record for each of its trials.
std::vector<TrialRecord> records(ValidationPlan* plan) {
  plan->scenes = {"office", "lab"};
  plan->trials = 3;
  plan->basin = true;
  std::vector<TrialRecord> out;
  int i = 0;
  for (const auto& spec : expandPlan(*plan)) {
    TrialRecord r;
    r.spec = spec;
    r.ran = true;
    r.converged = r.calibrator_converged = spec.perturb_deg < 15 || spec.trial == 0;
    r.rotation_deg = 0.05 + 0.01 * spec.trial;
    r.translation_cm = 0.5;
    for (int k = 0; k < 6; ++k) r.delta[k] = 0.01 * (k + 1) + 0.001 * (i % 5);
    r.reason = "converged";
    out.push_back(r);
    ++i;
  }
  return out;
}

}  // namespace

TEST(ReportFigures, DrawnByMatplotlib) {
  const fs::path out = freshDir("drawn");
  ValidationPlan plan;
  const auto recs = records(&plan);
  ReportContext ctx;
  ctx.command = "test";
  const ReportSummary s = writeReport(out, recs, plan, ctx);
  ASSERT_TRUE(s.figures_drawn) << s.figures_note;
  for (const char* png : {"extrinsics_table.png", "basin.png"}) {
    const Image8 img = readImage8(out / png);
    EXPECT_GT(img.width, 600) << png;
    EXPECT_GT(img.height, 200) << png;
  }
  const std::string md = readText(out / "report.md");
  EXPECT_NE(md.find("![converged extrinsics per axis](extrinsics_table.png)"), std::string::npos);
  EXPECT_NE(md.find("(basin.png)"), std::string::npos);
  EXPECT_EQ(md.find("Figures not drawn"), std::string::npos);
  EXPECT_TRUE(fs::exists(out / "figures.json"));
  fs::remove_all(out);
}

TEST(ReportFigures, WithoutMatplotlibTheReportSaysSoAndIsComplete) {
  const fs::path out = freshDir("absent");
  // A matplotlib that cannot be imported, ahead of the real one on the path.
  const fs::path fake = out / "fake" / "matplotlib";
  fs::create_directories(fake);
  std::ofstream(fake / "__init__.py") << "raise ImportError('No module named matplotlib')\n";
  ValidationPlan plan;
  const auto recs = records(&plan);
  ReportContext ctx;
  ctx.command = "test";
  const char* old = std::getenv("PYTHONPATH");
  const std::string saved = old ? old : "";
  setenv("PYTHONPATH", (out / "fake").c_str(), 1);
  const ReportSummary s = writeReport(out, recs, plan, ctx);
  if (old) setenv("PYTHONPATH", saved.c_str(), 1);
  else unsetenv("PYTHONPATH");
  EXPECT_FALSE(s.figures_drawn);
  EXPECT_NE(s.figures_note.find("matplotlib is not installed"), std::string::npos) << s.figures_note;
  EXPECT_FALSE(fs::exists(out / "basin.png"));
  const std::string md = readText(out / "report.md");
  EXPECT_NE(md.find("Figures not drawn: matplotlib is not installed"), std::string::npos) << md;
  EXPECT_EQ(md.find(".png)"), std::string::npos) << "no link to a figure that is not there";
  EXPECT_NE(md.find("## Accuracy per scene (Table 1)"), std::string::npos);
  EXPECT_TRUE(fs::exists(out / "trials.csv"));
  EXPECT_TRUE(fs::exists(out / "table_basin.md"));
  fs::remove_all(out);
}

TEST(ReportFigures, WithoutPythonTheReportSaysSo) {
  const fs::path out = freshDir("nopython");
  ValidationPlan plan;
  const auto recs = records(&plan);
  ReportContext ctx;
  ctx.plotter.python = "/nonexistent/python3";
  const ReportSummary s = writeReport(out, recs, plan, ctx);
  EXPECT_FALSE(s.figures_drawn);
  EXPECT_NE(s.figures_note.find("/nonexistent/python3 cannot be run"), std::string::npos) << s.figures_note;
  EXPECT_TRUE(fs::exists(out / "report.md"));
  fs::remove_all(out);
}
