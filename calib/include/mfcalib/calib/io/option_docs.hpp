#pragma once
// The option registry as documentation: the option tables of docs/calibrator.md (a test fails when
// the page's copy is stale) and a complete configuration file of the defaults, every key with its
// unit and meaning (`mfcalib options --markdown`, `mfcalib options --yaml`).
#include <string>

namespace mfcalib::calib {

/// Markdown: one table per group of options (key, default, unit, meaning), in registry order.
std::string optionTableMarkdown();

/// YAML: every option at its default, each with its unit and meaning as a comment. Reading it back
/// with --config changes nothing.
std::string defaultConfigYaml();

/// The lines docs/calibrator.md holds the generated tables between.
inline constexpr const char* kOptionDocsBegin = "<!-- BEGIN GENERATED OPTIONS (mfcalib options --markdown) -->";
inline constexpr const char* kOptionDocsEnd = "<!-- END GENERATED OPTIONS -->";

}  // namespace mfcalib::calib
