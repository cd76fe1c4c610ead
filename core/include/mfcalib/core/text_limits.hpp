#pragma once
// Bounded reading of untrusted input files. Every reader in core, the glTF loader and the
// calibrator's --config open and parse their files through these functions, so that no input can
// hang a tool (a FIFO, a device), exhaust the memory (/dev/zero, a huge file, YAML alias expansion)
// or overflow the stack (deep nesting), and every refusal is one line naming the file.
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <nlohmann/json_fwd.hpp>
#include <string>
#include <string_view>

namespace YAML {
class Node;
}

namespace mfcalib {

/// Limits on one text document.
struct TextLimits {
  /// Bytes of one calibration text (intrinsics, extrinsic, manifest, rig, --config): they are a
  /// few kilobytes; 4 MB leaves room for comments and long lists without reading a cloud by mistake.
  std::size_t max_bytes = std::size_t{4} << 20;
  /// Nesting of maps and lists. The deepest document the readers understand nests 4 levels (an
  /// OpenCalib JSON matrix); a recursive walk of 64 levels needs a few kilobytes of stack.
  int max_depth = 64;
  /// Nodes of a YAML document once its aliases are expanded: a document that refers to one anchor
  /// many times ("billion laughs") is small as text but any walk over it takes exponential time.
  std::size_t max_nodes = 1'000'000;
  void check() const;  ///< throws mfcalib::Error for a zero limit
};

/// The size of FILE when it is a regular file (symbolic links followed). Anything else is refused
/// by name before it is opened: "FILE: is a named pipe (FIFO), not a regular file (expected WHAT)",
/// likewise a device, a socket, a folder, a symbolic link loop, a missing file, no permission.
/// `what` ("camera intrinsics") may be empty.
std::uintmax_t regularFileSize(const std::filesystem::path& file, const std::string& what);

/// The whole of a regular file of at most `max_bytes` bytes, else mfcalib::Error naming it
/// ("too large for WHAT"). The file is opened non-blocking, so that a FIFO put in its place
/// between the check and the open cannot hang the reader either.
std::string readBoundedText(const std::filesystem::path& file, const std::string& what,
                            std::size_t max_bytes = TextLimits{}.max_bytes);

/// The deepest nesting of '[' and '{' in JSON text, strings skipped; counting stops once `stop`
/// is exceeded (the result is then stop + 1). Linear in the text, no recursion.
int jsonNestingDepth(std::string_view text, int stop);

/// JSON text -> tree. A syntax error is "SOURCE: JSON syntax error: ...", nesting deeper than
/// limits.max_depth "SOURCE: JSON nested deeper than N levels", both checked before a tree exists.
nlohmann::json parseJsonBounded(const std::string& text, const std::filesystem::path& source,
                                const TextLimits& limits = {});

/// YAML text -> tree. A syntax error is "SOURCE: YAML syntax error at line N: ...". Before the tree
/// is built, its size with every alias expanded (what a reader's walk would visit) is computed from
/// the parser's events in one pass, in time linear in the text: nesting deeper than
/// limits.max_depth, more than limits.max_nodes nodes, or an alias inside the node it refers to
/// (a cycle) is refused.
YAML::Node loadYamlBounded(const std::string& text, const std::filesystem::path& source,
                           const TextLimits& limits = {});

}  // namespace mfcalib
