#pragma once
// --edge-refinement, the same on every subcommand that simulates (simulate, bench, validate).
#include <CLI/CLI.hpp>
#include <map>
#include <string>

#include "mfcalib/sim/lidar_sim.hpp"

namespace mfcalib::cli {

inline CLI::Option* addEdgeRefinementFlag(CLI::App& sub, sim::EdgeRefinement& target) {
  return sub
      .add_option("--edge-refinement", target,
                  "local: a pulse across an edge traces the edge sub-rays of the cells the edge may cross; full: all")
      ->transform(CLI::CheckedTransformer(std::map<std::string, sim::EdgeRefinement>{{"local", sim::EdgeRefinement::kLocal},
                                                                                      {"full", sim::EdgeRefinement::kFull}})
                      .description(""))
      ->type_name("local|full")
      ->default_str(sim::edgeRefinementName(target));
}

}  // namespace mfcalib::cli
