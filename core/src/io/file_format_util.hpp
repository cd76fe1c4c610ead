#pragma once
// Private helpers shared by the camera, extrinsic and capture readers (not installed, not API).
// They turn every parse problem into one mfcalib::Error naming the file and the key.
#include <yaml-cpp/yaml.h>

#include <Eigen/Core>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "mfcalib/core/error.hpp"

namespace mfcalib::detail {

/// "unexpected YAML structure at line L, column C: ..." for a yaml-cpp exception thrown while a
/// reader walks the tree (a key looked up under a single value, a list where text was expected).
std::string yamlStructureMessage(const YAML::Exception& e);

/// Runs read(); a YAML::Exception escaping it becomes Error(file, yamlStructureMessage(e)), so that
/// a file of the right syntax but the wrong shape is still reported naming the file (found by
/// fuzz_camera and fuzz_extrinsic: yaml-cpp's BadSubscript reached the CLI without a file name).
/// Any other exception (std::bad_alloc included) becomes one line naming the file (withFileErrors).
template <typename F>
auto withYamlStructureErrors(const std::filesystem::path& file, F&& read) -> decltype(read()) {
  return withFileErrors(file, [&] {
    try {
      return read();
    } catch (const YAML::Exception& e) {
      throw Error(file, yamlStructureMessage(e));
    }
  });
}

/// Shortest text that reads back to the same double ("2152.8", not "2152.8000000000002").
std::string formatNumber(double v);

/// Text without a UTF-8 byte-order mark and without a leading OpenCV "%YAML:1.0" directive,
/// which yaml-cpp rejects (the YAML 1.x spelling is "%YAML 1.0"). `had_opencv_header` says
/// whether the directive was there.
std::string normaliseYamlText(const std::string& text, bool* had_opencv_header = nullptr);

/// Parses YAML text within the default TextLimits (loadYamlBounded): a syntax error becomes
/// Error(file, "YAML syntax error at line N: ..."), deep nesting or alias expansion a refusal.
YAML::Node parseYaml(const std::filesystem::path& file, const std::string& text);
/// Parses JSON text within the default TextLimits (parseJsonBounded); a syntax error becomes
/// Error(file, "JSON syntax error ...").
nlohmann::json parseJson(const std::filesystem::path& file, const std::string& text);
/// The same tree as a YAML node (numbers as shortest round-trip text), so one set of accessors
/// serves both syntaxes.
YAML::Node jsonToYaml(const nlohmann::json& j);

/// The whole of a small text file (a calibration file, a manifest): a regular file of at most
/// TextLimits::max_bytes (readBoundedText). A binary file (NUL bytes) is refused with
/// "FILE: binary file, not WHAT" so that a cloud or an image given by mistake gets a clear message
/// instead of a parser's confusion.
std::string readSmallText(const std::filesystem::path& file, const std::string& what);

/// First non-blank character of the text, or '\0'.
char firstNonBlank(const std::string& text);

/// A required child; `key` may be dotted ("param.cam_K") for the message. Throws "missing key".
YAML::Node require(const std::filesystem::path& file, const YAML::Node& parent, const std::string& key,
                   const std::string& where = "");
/// A finite number. Throws "KEY is not a number (got 'abc')".
double number(const std::filesystem::path& file, const YAML::Node& node, const std::string& what);
int integer(const std::filesystem::path& file, const YAML::Node& node, const std::string& what);
std::string text(const std::filesystem::path& file, const YAML::Node& node, const std::string& what);
/// A flat list of numbers; nested lists ([[a,b],[c,d]]) are flattened row by row.
std::vector<double> numbers(const std::filesystem::path& file, const YAML::Node& node, const std::string& what);
/// A rows x cols matrix from a flat or nested list of numbers; `what` names it in errors
/// ("camera_matrix must be 3x3 (9 numbers), got 6").
Eigen::MatrixXd matrix(const std::filesystem::path& file, const YAML::Node& node, int rows, int cols,
                       const std::string& what);
/// A {rows, cols, data} map (ROS camera_info, OpenCV !!opencv-matrix, OpenCalib JSON); rows and
/// cols are checked against the data and against the expected shape (-1: any).
Eigen::MatrixXd sizedMatrix(const std::filesystem::path& file, const YAML::Node& node, int rows, int cols,
                            const std::string& what);

/// Numbers separated by blanks and/or commas (brackets and semicolons are ignored). Throws
/// Error(file, "WHAT: 'x' is not a number") on anything else.
std::vector<double> parseNumberList(const std::filesystem::path& file, const std::string& line,
                                    const std::string& what);

/// Lines of the text split at the first ':' into (label, rest); blank lines and lines starting
/// with '#' are skipped. Lines without a label get an empty label.
struct LabelledLine {
  int line_number = 0;
  std::string label, rest;
};
std::vector<LabelledLine> labelledLines(const std::string& text);

/// Angle between two rotations, radians.
double rotationAngleBetween(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b);

}  // namespace mfcalib::detail
