#pragma once
// Subcommand registry: each cmd_*.cpp defines one subcommand and registers itself with
// MFCALIB_REGISTER_COMMAND, so adding a subcommand touches no other file.
#include <CLI/CLI.hpp>
#include <functional>
#include <string>
#include <vector>

namespace mfcalib::cli {

struct CommonFlags {
  bool quiet = false;    ///< no progress, only errors and the final summary line
};

/// setup(app, flags) adds the subcommand's options to `sub` and returns the function that runs it
/// (returning the process exit code). Throw mfcalib::Error for failures: main prints it on one line.
using RunFn = std::function<int()>;
using SetupFn = std::function<RunFn(CLI::App& sub, const CommonFlags& flags)>;

struct CommandInfo {
  std::string name;
  std::string description;
  int order;  ///< position in --help
  SetupFn setup;
};

std::vector<CommandInfo>& commandRegistry();

/// The text on one line (newlines become blanks): every message the CLI prints is one line.
std::string oneLine(std::string text);
/// Runs check() (flags -> options, options.check(), the output path): an mfcalib::Error it throws
/// is a bad command line, exit 2, whatever code the library gave it.
void rethrowAsUsage(const std::function<void()>& check);

struct Registrar {
  Registrar(std::string name, std::string description, int order, SetupFn setup) {
    commandRegistry().push_back({std::move(name), std::move(description), order, std::move(setup)});
  }
};

}  // namespace mfcalib::cli

#define MFCALIB_CONCAT_INNER(a, b) a##b
#define MFCALIB_CONCAT(a, b) MFCALIB_CONCAT_INNER(a, b)
#define MFCALIB_REGISTER_COMMAND(name, description, order, setup) \
  static ::mfcalib::cli::Registrar MFCALIB_CONCAT(mfcalib_registrar_, __LINE__)(name, description, order, setup)
