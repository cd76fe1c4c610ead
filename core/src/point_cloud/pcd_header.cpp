// The PCD header (v0.5-v0.7), validated key by key so that every inconsistency is one clear error.
#include <charconv>
#include <functional>
#include <limits>
#include <set>

#include "mfcalib/core/error.hpp"
#include "point_cloud/pcd.hpp"

namespace mfcalib::detail {

namespace {

std::vector<std::string> splitWords(const std::string& line) {
  std::vector<std::string> words;
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t' || line[i] == '\r')) ++i;
    std::size_t j = i;
    while (j < line.size() && !(line[j] == ' ' || line[j] == '\t' || line[j] == '\r')) ++j;
    if (j > i) words.push_back(line.substr(i, j - i));
    i = j;
  }
  return words;
}

bool parseUnsigned(const std::string& s, std::size_t& v) {
  unsigned long long x = 0;
  const auto res = std::from_chars(s.data(), s.data() + s.size(), x);
  if (res.ec != std::errc() || res.ptr != s.data() + s.size()) return false;
  if (x > std::numeric_limits<std::size_t>::max()) return false;
  v = static_cast<std::size_t>(x);
  return true;
}

bool typeFromPcd(char letter, std::size_t size, FieldType& t) {
  switch (letter) {
    case 'F':
      if (size == 4) t = FieldType::kF32;
      else if (size == 8) t = FieldType::kF64;
      else return false;
      return true;
    case 'U':
    case 'I': {
      const bool u = letter == 'U';
      if (size == 1) t = u ? FieldType::kU8 : FieldType::kI8;
      else if (size == 2) t = u ? FieldType::kU16 : FieldType::kI16;
      else if (size == 4) t = u ? FieldType::kU32 : FieldType::kI32;
      else if (size == 8) t = u ? FieldType::kU64 : FieldType::kI64;
      else return false;
      return true;
    }
    default: return false;
  }
}

// PCL computes offsets as it reads, so it needs FIELDS, SIZE, TYPE, COUNT in this order and before
// WIDTH and POINTS; we insist on that so that PCL's reading of the header cannot differ from ours.
const char* const kKeyOrder[] = {"VERSION", "FIELDS", "SIZE", "TYPE", "COUNT",
                                 "WIDTH", "HEIGHT", "VIEWPOINT", "POINTS", "DATA"};
constexpr int kKeyCount = 10;
constexpr int kKeyGroup[kKeyCount] = {-1, 1, 2, 3, 4, 5, 5, 5, 5, 6};  // VERSION may come anywhere

int keyIndex(const std::string& key) {
  if (key == "COLUMNS") return 1;  // the v0.5 spelling of FIELDS
  for (int k = 0; k < kKeyCount; ++k)
    if (key == kKeyOrder[k]) return k;
  return -1;
}

}  // namespace

char pcdTypeLetter(FieldType t) {
  if (t == FieldType::kF32 || t == FieldType::kF64) return 'F';
  if (t == FieldType::kI8 || t == FieldType::kI16 || t == FieldType::kI32 || t == FieldType::kI64) return 'I';
  return 'U';
}

std::vector<ColumnSpec> PcdHeader::columns() const {
  std::vector<ColumnSpec> cols;
  for (const PcdField& f : fields) {
    for (std::size_t k = 0; k < f.count; ++k) {
      ColumnSpec c;
      c.type = f.type;
      c.name = f.name == "_" ? "_" : f.count == 1 ? f.name : f.name + "_" + std::to_string(k);
      if (f.count > 1 && f.name != "_") c.group = f.name;
      cols.push_back(std::move(c));
    }
  }
  return cols;
}

std::vector<std::size_t> pcdColumnOffsets(const PcdHeader& h) {
  std::vector<std::size_t> offsets;
  for (const PcdField& f : h.fields)
    for (std::size_t k = 0; k < f.count; ++k) offsets.push_back(f.offset + k * static_cast<std::size_t>(fieldTypeSize(f.type)));
  return offsets;
}

std::vector<std::string> PcdHeader::fieldNames() const {
  std::vector<std::string> names;
  for (const PcdField& f : fields) names.push_back(f.name);
  return names;
}

namespace {

/// The header's key lines as written, before they are checked against each other.
struct HeaderLines {
  PcdHeader h;  ///< width, height, points, encoding, data_offset
  std::vector<std::string> names, types;
  std::vector<std::size_t> sizes, counts;
  bool seen[kKeyCount] = {};
  bool have_data = false;
};

using Fail = std::function<void(const std::string&)>;

/// Stores one key line's values; `where` names the line for errors.
void readKeyLine(int key, const std::vector<std::string>& args, std::size_t data_offset, const std::string& where,
                 const Fail& fail, HeaderLines* l) {
  const std::string name = kKeyOrder[key];
  if ((key >= 2 && key <= 4) && !l->seen[1]) fail(name + " comes before FIELDS" + where);
  switch (key) {
    case 0: break;  // VERSION: 0.5, 0.6 and .7 share the layout we read
    case 1: l->names = args; break;
    case 2:
    case 4:
      for (const std::string& a : args) {
        std::size_t v = 0;
        if (!parseUnsigned(a, v) || v == 0) fail(name + " value '" + a + "' is not a positive integer" + where);
        (key == 2 ? l->sizes : l->counts).push_back(v);
      }
      break;
    case 3: l->types = args; break;
    case 5:
    case 6:
    case 8: {
      std::size_t v = 0;
      if (args.size() != 1 || !parseUnsigned(args[0], v)) fail(name + " needs one non-negative integer" + where);
      (key == 5 ? l->h.width : key == 6 ? l->h.height : l->h.points) = v;
      break;
    }
    case 7:
      if (args.size() != 7) fail("VIEWPOINT needs 7 numbers (tx ty tz qw qx qy qz)" + where);
      break;
    case 9:
      if (args.size() != 1) fail("DATA needs one word (ascii, binary or binary_compressed)" + where);
      if (args[0] == "ascii") l->h.encoding = PcdEncoding::kAscii;
      else if (args[0] == "binary") l->h.encoding = PcdEncoding::kBinary;
      else if (args[0] == "binary_compressed") l->h.encoding = PcdEncoding::kBinaryCompressed;
      else fail("DATA '" + args[0] + "' is not ascii, binary or binary_compressed" + where);
      l->h.data_offset = data_offset;
      l->have_data = true;
      break;
  }
}

/// The lines up to DATA: each key once, in PCL's order (kKeyOrder).
HeaderLines readHeaderLines(std::string_view head, const Fail& fail) {
  HeaderLines l;
  int last_group = -1, last_key = -1;
  std::size_t pos = 0, line_no = 0;
  while (pos < head.size() && !l.have_data) {
    const std::size_t eol = head.find('\n', pos);
    const std::string line(head.substr(pos, eol == std::string::npos ? std::string::npos : eol - pos));
    pos = eol == std::string::npos ? head.size() : eol + 1;
    ++line_no;
    const std::vector<std::string> w = splitWords(line);
    if (w.empty() || w[0][0] == '#') continue;
    const int key = keyIndex(w[0]);
    const std::string where = " (line " + std::to_string(line_no) + ")";
    if (key < 0) fail("unknown line '" + line.substr(0, 40) + "'" + where);
    if (l.seen[key]) fail(std::string(kKeyOrder[key]) + " appears twice" + where);
    if (kKeyGroup[key] >= 0 && kKeyGroup[key] < last_group)
      fail(std::string(kKeyOrder[key]) + " must come before " + kKeyOrder[last_key] + where);
    l.seen[key] = true;
    if (kKeyGroup[key] >= 0) {
      last_group = kKeyGroup[key];
      last_key = key;
    }
    readKeyLine(key, std::vector<std::string>(w.begin() + 1, w.end()), pos, where, fail, &l);
  }
  if (!l.have_data && head.size() >= kMaxPcdHeaderBytes)
    fail("no DATA line in the first " + std::to_string(kMaxPcdHeaderBytes / 1024) +
         " KB (a PCD header is a few lines; this is not one, or it is far too long)");
  if (!l.have_data) fail("no DATA line (is the header complete?)");
  return l;
}

/// Every required key present, and one SIZE, TYPE and COUNT per field.
void checkKeys(const Fail& fail, HeaderLines* l) {
  if (l->names.empty()) fail("no FIELDS line");
  if (!l->seen[2]) fail("no SIZE line");
  if (!l->seen[3]) fail("no TYPE line");
  const std::size_t nf = l->names.size();
  auto countMismatch = [&](const char* what, std::size_t n) {
    fail("FIELDS lists " + std::to_string(nf) + " fields but " + what + " lists " + std::to_string(n));
  };
  if (l->sizes.size() != nf) countMismatch("SIZE", l->sizes.size());
  if (l->types.size() != nf) countMismatch("TYPE", l->types.size());
  if (l->seen[4] && l->counts.size() != nf) countMismatch("COUNT", l->counts.size());
  if (!l->seen[4]) l->counts.assign(nf, 1);
  if (!l->seen[5]) fail("no WIDTH line");
  if (!l->seen[8]) fail("no POINTS line");
  if (!l->seen[6]) l->h.height = 1;
}

/// The fields' types and byte offsets within a point; x, y and z present, each of COUNT 1.
void layOutFields(const HeaderLines& l, const Fail& fail, PcdHeader* h) {
  std::set<std::string> unique;
  std::size_t offset = 0, columns = 0;
  for (std::size_t k = 0; k < l.names.size(); ++k) {
    PcdField f;
    f.name = l.names[k];
    if (f.name != "_" && !unique.insert(f.name).second) fail("field '" + f.name + "' appears twice");
    if (l.types[k].size() != 1 || !typeFromPcd(l.types[k][0], l.sizes[k], f.type))
      fail("field '" + f.name + "': TYPE " + l.types[k] + " with SIZE " + std::to_string(l.sizes[k]) +
           " is not a valid pair (I/U with 1, 2, 4, 8; F with 4, 8)");
    f.count = l.counts[k];
    if (f.count > kMaxPcdColumns) fail("field '" + f.name + "': COUNT " + std::to_string(f.count) + " is implausible");
    columns += f.count;
    if (columns > kMaxPcdColumns)
      fail("the fields declare over " + std::to_string(kMaxPcdColumns) + " values per point (COUNT summed): implausible");
    if ((f.name == "x" || f.name == "y" || f.name == "z") && f.count != 1)
      fail("field '" + f.name + "' must have COUNT 1");
    f.offset = offset;
    offset += l.sizes[k] * f.count;
    h->fields.push_back(std::move(f));
  }
  h->point_step = offset;
  for (const char* axis : {"x", "y", "z"})
    if (!unique.count(axis)) fail(std::string("no field '") + axis + "' (FIELDS is required to list x, y and z)");
}

}  // namespace

PcdHeader parsePcdHeader(const std::filesystem::path& file, std::string_view head) {
  const Fail fail = [&](const std::string& what) { throw Error(file, "PCD header: " + what); };
  HeaderLines l = readHeaderLines(head, fail);
  checkKeys(fail, &l);
  PcdHeader h = l.h;
  layOutFields(l, fail, &h);
  if (h.height != 0 && h.width > std::numeric_limits<std::size_t>::max() / h.height)
    fail("WIDTH x HEIGHT overflows");
  if (h.width * h.height != h.points)
    fail("POINTS " + std::to_string(h.points) + " is not WIDTH x HEIGHT = " + std::to_string(h.width) + " x " +
         std::to_string(h.height));
  if (h.points > std::numeric_limits<std::size_t>::max() / h.point_step) fail("POINTS x point size overflows");
  return h;
}

}  // namespace mfcalib::detail
