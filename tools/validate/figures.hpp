#pragma once
// The validation report's figures, drawn by matplotlib through the Python package's plotter
// (tools/python/mfcalib/plots.py) from the files the report already writes (trials.csv, the beam
// study's bins CSV). The report lists what to draw in figures.json; the plotter reads it, so the
// same figures can be drawn again, or differently, from a finished report folder:
//   python3 tools/python/mfcalib/plots.py OUT/figures.json
// Without matplotlib (or python3) nothing is drawn and the outcome says so; the report is complete
// without its figures.
#include <filesystem>
#include <string>
#include <vector>

namespace mfcalib::validate {

struct FigureSpec {
  std::string kind;    ///< "extrinsics" (converged extrinsics per axis and scene), "sweep", "beam"
  std::string title;
  std::string data;    ///< input file in the report folder (trials.csv, beam_bins_*.csv)
  std::string output;  ///< PNG in the report folder
  std::string study;   ///< extrinsics, sweep: the trials.csv study to draw
  std::string x;       ///< sweep: the trials.csv column on the x axis (perturb_deg, integration_s)
  bool log_x = false;
};

struct PlotterOptions {
  /// The interpreter: $MFCALIB_PYTHON, else the one CMake found (Debian's /usr/bin/python3).
  std::string python;
  /// plots.py: $MFCALIB_PLOTTER, else the source tree's tools/python/mfcalib/plots.py.
  std::filesystem::path script;
  static PlotterOptions fromEnvironment();
};

struct FigureOutcome {
  bool drawn = false;
  std::string message;  ///< why not, when not drawn ("matplotlib is not installed ...")
  std::vector<std::filesystem::path> files;
};

/// Writes OUT/figures.json and runs the plotter on it. Never throws for a missing plotting stack;
/// throws mfcalib::Error only when figures.json cannot be written.
FigureOutcome drawFigures(const std::filesystem::path& out_dir, const std::vector<FigureSpec>& figures,
                          const PlotterOptions& plotter = PlotterOptions::fromEnvironment());

}  // namespace mfcalib::validate
