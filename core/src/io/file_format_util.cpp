#include "io/file_format_util.hpp"

#include <Eigen/Dense>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <sstream>

#include "mfcalib/core/atomic_file.hpp"
#include "mfcalib/core/error.hpp"
#include "mfcalib/core/se3.hpp"
#include "mfcalib/core/text_limits.hpp"

namespace mfcalib::detail {

namespace fs = std::filesystem;

std::string formatNumber(double v) {
  if (v == 0.0) return "0";  // also turns -0 into 0
  char buf[64];
  const auto res = std::to_chars(buf, buf + sizeof(buf), v);
  return std::string(buf, res.ptr);
}

std::string normaliseYamlText(const std::string& text, bool* had_opencv_header) {
  std::string t = text;
  if (t.size() >= 3 && static_cast<unsigned char>(t[0]) == 0xEF && static_cast<unsigned char>(t[1]) == 0xBB &&
      static_cast<unsigned char>(t[2]) == 0xBF)
    t.erase(0, 3);
  bool header = false;
  // OpenCV FileStorage writes "%YAML:1.0" (no blank) as its first line; replace the whole line by a
  // comment so that line numbers in later messages stay right.
  const std::size_t start = t.find_first_not_of(" \t\r\n");
  if (start != std::string::npos && t.compare(start, 5, "%YAML") == 0) {
    header = true;
    const std::size_t eol = t.find('\n', start);
    t.replace(start, (eol == std::string::npos ? t.size() : eol) - start, "# %YAML directive");
  }
  if (had_opencv_header) *had_opencv_header = header;
  return t;
}

std::string yamlStructureMessage(const YAML::Exception& e) {
  std::string msg = e.msg;
  // yaml-cpp's wording is for programmers.
  const std::string subscript = "operator[] call on a scalar";
  if (msg.rfind(subscript, 0) == 0) msg = "a key is looked up under a single value, not a map" + msg.substr(subscript.size());
  std::string where;
  if (!e.mark.is_null())
    where = " at line " + std::to_string(e.mark.line + 1) + ", column " + std::to_string(e.mark.column + 1);
  return "unexpected YAML structure" + where + ": " + msg;
}

YAML::Node parseYaml(const fs::path& file, const std::string& text) { return loadYamlBounded(text, file); }

nlohmann::json parseJson(const fs::path& file, const std::string& text) { return parseJsonBounded(text, file); }

YAML::Node jsonToYaml(const nlohmann::json& j) {
  YAML::Node n;
  switch (j.type()) {
    case nlohmann::json::value_t::object:
      n = YAML::Node(YAML::NodeType::Map);
      for (auto it = j.begin(); it != j.end(); ++it) n[it.key()] = jsonToYaml(it.value());
      return n;
    case nlohmann::json::value_t::array:
      n = YAML::Node(YAML::NodeType::Sequence);
      for (const auto& v : j) n.push_back(jsonToYaml(v));
      return n;
    case nlohmann::json::value_t::string: return YAML::Node(j.get<std::string>());
    case nlohmann::json::value_t::boolean: return YAML::Node(j.get<bool>() ? "true" : "false");
    case nlohmann::json::value_t::number_integer: return YAML::Node(std::to_string(j.get<std::int64_t>()));
    case nlohmann::json::value_t::number_unsigned: return YAML::Node(std::to_string(j.get<std::uint64_t>()));
    case nlohmann::json::value_t::number_float: return YAML::Node(formatNumber(j.get<double>()));
    case nlohmann::json::value_t::null:
    default: return YAML::Node(YAML::NodeType::Null);
  }
}

std::string readSmallText(const fs::path& file, const std::string& what) {
  std::string t = readBoundedText(file, what);
  if (t.find('\0') != std::string::npos) throw Error(file, "binary file, not " + what);
  return t;
}

char firstNonBlank(const std::string& text) {
  for (char c : text)
    if (!std::isspace(static_cast<unsigned char>(c)) && c != '\xEF' && c != '\xBB' && c != '\xBF') return c;
  return '\0';
}

YAML::Node require(const fs::path& file, const YAML::Node& parent, const std::string& key, const std::string& where) {
  const std::string full = where.empty() ? key : where + "." + key;
  if (!parent.IsMap()) throw Error(file, "expected a map holding '" + full + "'");
  YAML::Node n = parent[key];
  if (!n.IsDefined() || n.IsNull()) throw Error(file, "missing key '" + full + "'");
  return n;
}

namespace {
std::string shown(const YAML::Node& node) {
  if (node.IsScalar()) return "'" + node.Scalar() + "'";
  if (node.IsSequence()) return "a list";
  if (node.IsMap()) return "a map";
  return "nothing";
}

bool parseDouble(const std::string& s, double* v) {
  if (s.empty()) return false;
  const char* begin = s.c_str();
  char* end = nullptr;
  *v = std::strtod(begin, &end);
  return end == begin + s.size();
}
}  // namespace

double number(const fs::path& file, const YAML::Node& node, const std::string& what) {
  double v = 0.0;
  if (!node.IsScalar() || !parseDouble(node.Scalar(), &v))
    throw Error(file, what + " is not a number (got " + shown(node) + ")");
  if (!std::isfinite(v)) throw Error(file, what + " is not finite (got " + shown(node) + ")");
  return v;
}

int integer(const fs::path& file, const YAML::Node& node, const std::string& what) {
  const double v = number(file, node, what);
  if (v != std::floor(v) || std::fabs(v) > 1e9) throw Error(file, what + " must be a whole number (got " + shown(node) + ")");
  return static_cast<int>(v);
}

std::string text(const fs::path& file, const YAML::Node& node, const std::string& what) {
  if (!node.IsScalar()) throw Error(file, what + " must be a text value (got " + shown(node) + ")");
  return node.Scalar();
}

std::vector<double> numbers(const fs::path& file, const YAML::Node& node, const std::string& what) {
  if (!node.IsSequence()) throw Error(file, what + " must be a list of numbers (got " + shown(node) + ")");
  std::vector<double> out;
  for (std::size_t i = 0; i < node.size(); ++i) {
    const YAML::Node& e = node[i];
    if (e.IsSequence()) {
      const auto row = numbers(file, e, what + "[" + std::to_string(i) + "]");
      out.insert(out.end(), row.begin(), row.end());
    } else {
      out.push_back(number(file, e, what + "[" + std::to_string(i) + "]"));
    }
  }
  return out;
}

Eigen::MatrixXd matrix(const fs::path& file, const YAML::Node& node, int rows, int cols, const std::string& what) {
  const std::vector<double> v = numbers(file, node, what);
  // A nested list must have the right number of rows too, not only the right count.
  if (node.size() > 0 && node[0].IsSequence() && static_cast<int>(node.size()) != rows) {
    const std::size_t c = node[0].size();
    throw Error(file, what + " must be " + std::to_string(rows) + "x" + std::to_string(cols) + ", got " +
                          std::to_string(node.size()) + "x" + std::to_string(c));
  }
  if (static_cast<int>(v.size()) != rows * cols)
    throw Error(file, what + " must be " + std::to_string(rows) + "x" + std::to_string(cols) + " (" +
                          std::to_string(rows * cols) + " numbers), got " + std::to_string(v.size()) + " numbers");
  Eigen::MatrixXd M(rows, cols);
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c) M(r, c) = v[static_cast<std::size_t>(r * cols + c)];
  return M;
}

Eigen::MatrixXd sizedMatrix(const fs::path& file, const YAML::Node& node, int rows, int cols, const std::string& what) {
  if (!node.IsMap()) throw Error(file, what + " must be a map with rows, cols and data (got " + shown(node) + ")");
  const int r = integer(file, require(file, node, "rows", what), what + ".rows");
  const int c = integer(file, require(file, node, "cols", what), what + ".cols");
  const std::string shape = std::to_string(r) + "x" + std::to_string(c);
  if ((rows >= 0 && r != rows) || (cols >= 0 && c != cols))
    throw Error(file, what + " must be " + (rows >= 0 ? std::to_string(rows) : "N") + "x" +
                          (cols >= 0 ? std::to_string(cols) : "N") + ", got " + shape);
  if (r < 0 || c < 0) throw Error(file, what + " has a negative size " + shape);
  const std::vector<double> v = numbers(file, require(file, node, "data", what), what + ".data");
  if (static_cast<int>(v.size()) != r * c)
    throw Error(file, what + " says " + shape + " but its data holds " + std::to_string(v.size()) + " numbers");
  Eigen::MatrixXd M(r, c);
  for (int i = 0; i < r; ++i)
    for (int j = 0; j < c; ++j) M(i, j) = v[static_cast<std::size_t>(i * c + j)];
  return M;
}

std::vector<double> parseNumberList(const fs::path& file, const std::string& line, const std::string& what) {
  std::string s = line;
  for (char& ch : s)
    if (ch == ',' || ch == ';' || ch == '[' || ch == ']' || ch == '\t' || ch == '\r') ch = ' ';
  std::istringstream in(s);
  std::vector<double> out;
  std::string tok;
  while (in >> tok) {
    double v = 0.0;
    if (!parseDouble(tok, &v)) throw Error(file, what + ": '" + tok + "' is not a number");
    if (!std::isfinite(v)) throw Error(file, what + ": '" + tok + "' is not finite");
    out.push_back(v);
  }
  return out;
}

std::vector<LabelledLine> labelledLines(const std::string& text) {
  std::vector<LabelledLine> out;
  std::istringstream in(text);
  std::string line;
  int n = 0;
  while (std::getline(in, line)) {
    ++n;
    const std::size_t first = line.find_first_not_of(" \t\r");
    if (first == std::string::npos || line[first] == '#') continue;
    LabelledLine l;
    l.line_number = n;
    const std::size_t colon = line.find(':');
    // A label is a name before ':' (letters, digits, '_'); anything else is an unlabelled row.
    bool is_label = colon != std::string::npos && colon > first;
    for (std::size_t i = first; is_label && i < colon; ++i)
      is_label = std::isalnum(static_cast<unsigned char>(line[i])) || line[i] == '_';
    if (is_label) {
      l.label = line.substr(first, colon - first);
      l.rest = line.substr(colon + 1);
    } else {
      l.rest = line.substr(first);
    }
    out.push_back(l);
  }
  return out;
}

double rotationAngleBetween(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) {
  return so3Log(a.transpose() * b).norm();
}

}  // namespace mfcalib::detail
