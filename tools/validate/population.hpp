#pragma once
// Population runs: a validation over N fresh population members (sim/scene_population.hpp) instead
// of the bundled scenes. Each member is one capture (its own scene, rig, camera, LiDAR model and
// integration time), simulated once and calibrated from `trials` starts perturbed like the bundled
// scenes' trials. Which seeds the members get:
//   a range A-B      members A, A+1, ... (N of them, at most B - A + 1);
//   a string S       member i gets memberSeed(seedFromString(S), i): reproducible for S, new for
//                    every S (CI draws S from the commit hash), never a tuning seed.
// Seeds of the tuning range (sim::kTuningSeedFirst..kTuningSeedLast) are what development looks at;
// a run that uses any of them must say it is a tuning run, and the report names the set it used.
#include <cstdint>
#include <string>
#include <vector>

#include "mfcalib/sim/scene_population.hpp"

namespace mfcalib::validate {

struct PopulationPlan {
  int members = 0;                    ///< N; 0 = no population (the plan's bundled scenes only)
  std::uint64_t seed_first = 0, seed_last = 0;  ///< a range A-B, A >= 1 (0-0: no range)
  std::string seed_from;              ///< the text the members' seeds are drawn from
  bool tuning = false;                ///< the run may use tuning seeds (and says it is a tuning run)
  sim::PopulationOptions options;     ///< kinds, LiDAR models, integration policy, image scale
  /// The run's simulation flags as given (" --sub-rays 16 ..."), recorded for the commands that
  /// reproduce a member (reproduceCommand), so that merged shards print the same commands.
  std::string sim_flags;
  // False accepts: the calibrator says converged while the error exceeds these (the bounds).
  double livox_max_rotation_deg = 0.5, livox_max_translation_cm = 3.0;
  double spinning_max_rotation_deg = 1.0, spinning_max_translation_cm = 20.0;
  // Accuracy targets, reported beside the convergence rate.
  double livox_target_rotation_deg = 0.1, livox_target_translation_cm = 1.0;
  double spinning_target_rotation_deg = 0.5, spinning_target_translation_cm = 10.0;

  bool active() const { return members > 0; }
  /// Throws mfcalib::Error (usage) for an empty range, N beyond the range, both or neither seed
  /// source, or tuning seeds without `tuning`.
  void check() const;
  /// The members' seeds, in member order.
  std::vector<std::uint64_t> seeds() const;
  /// "tuning" when any seed lies in the tuning range, else "evaluation".
  std::string seedSet() const;
  /// Human-readable seed source: "seeds 1001-1010" or "seeds drawn from 'abc' (64-bit)".
  std::string seedSource() const;
};

/// Member `index` of the population drawn from `base` (splitmix64 of base and index), moved above
/// the tuning range when it falls inside it.
std::uint64_t memberSeed(std::uint64_t base, int index);

/// Parses "A-B" (1 <= A <= B, decimal 64-bit). Throws mfcalib::Error (usage) otherwise.
std::pair<std::uint64_t, std::uint64_t> parseSeedRange(const std::string& text);

/// The bundled scenes' trials count as "table" trials; a member's as "population" trials, with the
/// scene named by memberSceneName (kind and seed, e.g. "lot-123").
constexpr const char* kPopulationStudy = "population";
std::string memberSceneName(const sim::PopulationMember& m);

/// Spinning models are judged as single sweeps (looser bounds), Risley models as accumulating Livox.
bool isSpinningModel(const std::string& lidar_model);

struct ErrorBounds {
  double rotation_deg = 0, translation_cm = 0;
};
/// False-accept bounds and accuracy targets of a member trial's LiDAR model.
ErrorBounds falseAcceptBounds(const PopulationPlan& p, const std::string& lidar_model);
ErrorBounds accuracyTarget(const PopulationPlan& p, const std::string& lidar_model);

/// The shell commands that rebuild a member's capture and rerun its trials alone (the report's and
/// the gate's reproduction line). `extra` holds the run's other flags (perturbation, starts, seed,
/// simulation settings), as written.
std::string reproduceCommand(const PopulationPlan& p, std::uint64_t member_seed, const std::string& extra);

/// The flags that draw the same member as `p` (--population-kinds ... for `mfcalib scene`).
std::string populationOptionFlags(const PopulationPlan& p);

}  // namespace mfcalib::validate
