// mfcalib options: every calibrator option with its default, unit and meaning, from the option
// registry. --yaml prints a configuration file of the defaults (for --config), --markdown the
// tables of docs/calibrator.md.
#include <iostream>
#include <memory>

#include "command.hpp"
#include "mfcalib/core/error.hpp"

#ifdef MFCALIB_HAVE_CALIB
#include "mfcalib/calib/io/option_docs.hpp"

namespace {

struct OptionsFlags {
  bool markdown = false, yaml = false;
};

mfcalib::cli::RunFn setupOptions(CLI::App& sub, const mfcalib::cli::CommonFlags&) {
  auto f = std::make_shared<OptionsFlags>();
  auto* md = sub.add_flag("--markdown", f->markdown, "The option tables of docs/calibrator.md (the default)");
  sub.add_flag("--yaml", f->yaml, "A configuration file of the defaults, every key with its unit and meaning")->excludes(md);
  return [f]() {
    std::cout << (f->yaml ? mfcalib::calib::defaultConfigYaml() : mfcalib::calib::optionTableMarkdown()) << std::flush;
    return 0;
  };
}

}  // namespace

MFCALIB_REGISTER_COMMAND("options", "Print every calibrator option: default, unit, meaning (--yaml: a config file)", 45,
                         setupOptions);
#endif
