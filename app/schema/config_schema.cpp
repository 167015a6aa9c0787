#include "app/schema/config_schema.h"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <optional>
#include <set>
#include <utility>

#include <yaml-cpp/yaml.h>

#include "app/schema/yaml_walk.h"
#include "base/demand.h"
#include "base/files.h"

namespace app::schema {
namespace {

namespace fs = std::filesystem;
using internal::Binding;
using internal::Value;
using internal::ValueKind;

// Top-level keys that are not fields of the root struct.
constexpr const char* kExtends = "extends";
constexpr const char* kName = "name";
constexpr const char* kDescription = "description";
constexpr const char* kSweep = "sweep";
constexpr const char* kCompare = "compare";
// A dotted key that is not a field: the test suite's named conditions, each a mapping of overrides.
constexpr const char* kSuite = "eval.suite";
const std::vector<std::string> kReserved = {kExtends, kName, kDescription, kSweep, kCompare};

constexpr const char* kOverrideFile = "--set";
// The name of an experiment made of defaults and overrides only.
constexpr const char* kDefaultName = "defaults";

// Beyond this many failing variants the rest say nothing new.
constexpr std::size_t kMaxReportedVariantIssues = 10;
// Variant names become folder names; keep them well under the usual 255-byte limit.
constexpr std::size_t kMaxVariantNameChars = 160;
// FNV-1a, a hash that is the same on every platform, so truncated variant names are stable.
constexpr std::uint64_t kFnvOffset = 14695981039346656037ull;
constexpr std::uint64_t kFnvPrime = 1099511628211ull;
// Doubles hold every integer up to 2^53 exactly; beyond it a float literal may not be the integer
// meant.
constexpr double kMaxExactInteger = 9007199254740992.0;
// A suggestion is offered only when fewer edits than this separate the keys (by key length).
constexpr std::size_t kShortKeyChars = 4;
constexpr std::size_t kMediumKeyChars = 8;
constexpr int kShortKeyEdits = 1;
constexpr int kMediumKeyEdits = 2;
constexpr int kLongKeyEdits = 3;
// A typed segment that is a prefix of a known one (`batch` of `batch_size`) must be this long.
constexpr std::size_t kMinPrefixChars = 3;

// ---------------------------------------------------------------------------------------------
// Small text helpers

std::string Trim(const std::string& s) {
  const auto first = s.find_first_not_of(" \t");
  if (first == std::string::npos) return "";
  const auto last = s.find_last_not_of(" \t");
  return s.substr(first, last - first + 1);
}

std::string Join(const std::vector<std::string>& parts, const std::string& sep) {
  std::string out;
  for (std::size_t i = 0; i < parts.size(); ++i) {
    if (i > 0) out += sep;
    out += parts[i];
  }
  return out;
}

std::vector<std::string> Split(const std::string& key, char sep) {
  std::vector<std::string> parts;
  std::string::size_type start = 0;
  while (true) {
    const auto dot = key.find(sep, start);
    parts.push_back(key.substr(start, dot - start));
    if (dot == std::string::npos) break;
    start = dot + 1;
  }
  return parts;
}

std::string LastSegment(const std::string& key) {
  const auto dot = key.rfind('.');
  return dot == std::string::npos ? key : key.substr(dot + 1);
}

std::string Parent(const std::string& key) {
  const auto dot = key.rfind('.');
  return dot == std::string::npos ? "" : key.substr(0, dot);
}

std::string QuoteString(const std::string& s) {
  std::string out = "\"";
  for (const unsigned char c : s) {
    switch (c) {
      case '"':
        out += "\\\"";
        break;
      case '\\':
        out += "\\\\";
        break;
      case '\n':
        out += "\\n";
        break;
      case '\t':
        out += "\\t";
        break;
      case '\r':
        out += "\\r";
        break;
      default:
        if (std::iscntrl(c)) {
          // YAML's own escape for a byte, so the string reads back unchanged.
          constexpr char kHexDigits[] = "0123456789abcdef";
          out += "\\x";
          out += kHexDigits[c >> 4];
          out += kHexDigits[c & 0xf];
        } else {
          out += static_cast<char>(c);
        }
    }
  }
  return out + "\"";
}

// A string YAML reads back as that same string without quotes: a word that no YAML reader takes for
// a number, a bool or null.
bool IsSafePlain(const std::string& s) {
  static const std::set<std::string> kWords = {"true", "false", "yes",  "no",  "on", "off",
                                               "y",    "n",     "null", "nan", "inf"};
  if (s.empty() || !std::isalpha(static_cast<unsigned char>(s[0]))) return false;
  std::string lower;
  for (const char c : s) {
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == '.' ||
          c == '/')) {
      return false;
    }
    lower += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  }
  return kWords.count(lower) == 0;
}

// A value as YAML flow text that parses back to the same value.
struct ValueFormatter {
  std::string operator()(double x) const { return base::FormatNumber(x); }
  std::string operator()(std::int64_t x) const { return std::to_string(x); }
  std::string operator()(std::uint64_t x) const { return std::to_string(x); }
  std::string operator()(bool x) const { return x ? "true" : "false"; }
  std::string operator()(const std::string& x) const { return IsSafePlain(x) ? x : QuoteString(x); }
  template <class T>
  std::string operator()(const std::vector<T>& xs) const {
    std::vector<std::string> parts;
    for (const auto& x : xs) parts.push_back((*this)(x));
    return "[" + Join(parts, ", ") + "]";
  }
};

std::string FormatValue(const Value& value) {
  return std::visit(ValueFormatter{}, value);
}

bool IsKeyChar(char c) {
  return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_';
}

// ---------------------------------------------------------------------------------------------
// Describing keys

std::string UnitSuffix(const Binding& b) {
  return b.unit.empty() || b.unit == "1" ? "" : " " + b.unit;
}

std::string TypeName(const Binding& b) {
  switch (b.kind) {
    case ValueKind::kDouble:
      return "number";
    case ValueKind::kInt:
      return "integer";
    case ValueKind::kUInt:
      return "unsigned integer";
    case ValueKind::kBool:
      return "bool";
    case ValueKind::kString:
      return "string";
    case ValueKind::kDoubleList:
      return b.fixed_size > 0 ? "list of " + std::to_string(b.fixed_size) + " numbers"
                              : "list of numbers";
    case ValueKind::kIntList:
      return b.fixed_size > 0 ? "list of " + std::to_string(b.fixed_size) + " integers"
                              : "list of integers";
    case ValueKind::kStringList:
      return "list of strings";
  }
  GAITLAB_DEMAND(false && "unknown ValueKind");
  return "";
}

std::string AllowedText(const Binding& b) {
  switch (b.kind) {
    case ValueKind::kDouble:
    case ValueKind::kDoubleList:
    case ValueKind::kInt:
    case ValueKind::kIntList:
    case ValueKind::kUInt:
      return b.range.unbounded() ? "" : b.range.ToString();
    case ValueKind::kBool:
      return "true | false";
    case ValueKind::kString:
    case ValueKind::kStringList:
      return Join(b.choices, " | ");
  }
  return "";
}

// "a number in (0, 1] kg", "one of fused | force", "a list of 3 numbers, each in (0, 2] m".
std::string Expected(const Binding& b) {
  const std::string range = b.range.unbounded() ? "" : b.range.ToString() + UnitSuffix(b);
  const std::string choices = Join(b.choices, " | ");
  switch (b.kind) {
    case ValueKind::kDouble:
      return range.empty() ? "a number" : "a number in " + range;
    case ValueKind::kInt:
      return range.empty() ? "an integer" : "an integer in " + range;
    case ValueKind::kUInt:
      return range.empty() ? "an unsigned integer" : "an unsigned integer in " + range;
    case ValueKind::kBool:
      return "true or false";
    case ValueKind::kString:
      return choices.empty() ? "a string" : "one of " + choices;
    case ValueKind::kDoubleList:
    case ValueKind::kIntList: {
      std::string what = "a list of ";
      if (b.fixed_size > 0) {
        what += std::to_string(b.fixed_size) + " ";
      } else if (b.count.max != std::numeric_limits<std::size_t>::max()) {
        what += std::to_string(b.count.min) + " to " + std::to_string(b.count.max) + " ";
      } else if (b.count.min > 0) {
        what += "at least " + std::to_string(b.count.min) + " ";
      }
      what += b.kind == ValueKind::kDoubleList ? "numbers" : "integers";
      return range.empty() ? what : what + ", each in " + range;
    }
    case ValueKind::kStringList:
      return choices.empty() ? "a list of strings" : "a list of strings, each one of " + choices;
  }
  return "";
}

// What the user wrote, for "got ...": at most kMaxShownChars, so that a huge or aliased value is
// not printed whole.
constexpr std::size_t kMaxShownChars = 120;

void DescribeInto(const YAML::Node& node, std::string* out) {
  if (out->size() > kMaxShownChars) return;
  switch (node.Type()) {
    case YAML::NodeType::Null:
    case YAML::NodeType::Undefined:
      *out += "nothing";
      return;
    case YAML::NodeType::Map:
      *out += "a mapping";
      return;
    case YAML::NodeType::Sequence: {
      *out += "[";
      bool first = true;
      for (const auto& element : node) {
        if (out->size() > kMaxShownChars) break;
        if (!first) *out += ", ";
        first = false;
        DescribeInto(element, out);
      }
      *out += "]";
      return;
    }
    case YAML::NodeType::Scalar:
      *out += node.Tag() == "!" ? QuoteString(node.Scalar()) : node.Scalar();
      return;
  }
}

std::string Describe(const YAML::Node& node) {
  std::string out;
  DescribeInto(node, &out);
  if (out.size() > kMaxShownChars) {
    out.resize(kMaxShownChars);
    out += "…";
    if (node.IsSequence()) out += " (" + std::to_string(node.size()) + " elements)";
  }
  return out;
}

// Walks `node` once, aliases expanded, and says why it cannot be walked further: an alias inside
// the node it names (a cycle, which every later walk would follow forever), nesting deeper than
// kMaxYamlDepth, or more than kMaxYamlNodes nodes. Empty when none holds. `path` holds the node's
// ancestors, so the check stops at the first cycle and no deeper than the depth limit.
std::string Unwalkable(const YAML::Node& node, std::vector<YAML::Node>* path, std::size_t* budget) {
  if (*budget == 0) {
    return "more than " + std::to_string(kMaxYamlNodes) +
           " YAML nodes once its aliases are expanded (the limit)";
  }
  --*budget;
  if (!node.IsSequence() && !node.IsMap()) return "";
  if (path->size() >= kMaxYamlDepth) {
    return "lists and mappings nested more than " + std::to_string(kMaxYamlDepth) +
           " deep (the limit)";
  }
  for (const YAML::Node& ancestor : *path) {
    if (ancestor.is(node)) {
      return "an alias (*NAME) inside the anchor (&NAME) it names, a cycle (at line " +
             std::to_string(node.Mark().line + 1) + ")";
    }
  }
  path->push_back(node);
  std::string reason;
  for (const auto& child : node) {
    reason = node.IsMap() ? Unwalkable(child.first, path, budget) : Unwalkable(child, path, budget);
    if (reason.empty() && node.IsMap()) reason = Unwalkable(child.second, path, budget);
    if (!reason.empty()) break;
  }
  path->pop_back();
  return reason;
}

std::string Unwalkable(const YAML::Node& node) {
  std::vector<YAML::Node> path;
  std::size_t budget = kMaxYamlNodes;
  return Unwalkable(node, &path, &budget);
}

// 1-based line of a node, 0 when yaml-cpp does not know it.
int LineOf(const YAML::Node& node) {
  const YAML::Mark mark = node.Mark();
  return mark.line < 0 ? 0 : mark.line + 1;
}

// ---------------------------------------------------------------------------------------------
// Parsing scalars strictly: a quoted scalar is a string, whatever it looks like.

bool IsPlain(const YAML::Node& node) {
  return node.IsScalar() && node.Tag() != "!";
}

bool ParseDouble(const YAML::Node& node, double* out) {
  if (!IsPlain(node)) return false;
  std::string text = node.Scalar();
  static const std::vector<std::string> kInf = {".inf", ".Inf", ".INF", "+.inf", "+.Inf", "+.INF"};
  static const std::vector<std::string> kNegInf = {"-.inf", "-.Inf", "-.INF"};
  static const std::vector<std::string> kNan = {".nan", ".NaN", ".NAN"};
  auto in = [&text](const std::vector<std::string>& spellings) {
    return std::find(spellings.begin(), spellings.end(), text) != spellings.end();
  };
  if (in(kInf)) return *out = std::numeric_limits<double>::infinity(), true;
  if (in(kNegInf)) return *out = -std::numeric_limits<double>::infinity(), true;
  if (in(kNan)) return *out = std::numeric_limits<double>::quiet_NaN(), true;
  if (!text.empty() && text[0] == '+') text.erase(0, 1);
  if (text.empty() ||
      !(std::isdigit(static_cast<unsigned char>(text[0])) || text[0] == '-' || text[0] == '.')) {
    return false;  // from_chars would take "inf" and "nan", which YAML spells differently
  }
  const auto result = std::from_chars(text.data(), text.data() + text.size(), *out);
  return result.ec == std::errc() && result.ptr == text.data() + text.size();
}

template <class Int>
bool ParseInteger(const YAML::Node& node, Int* out) {
  if (!IsPlain(node)) return false;
  std::string text = node.Scalar();
  if (!text.empty() && text[0] == '+') text.erase(0, 1);
  if (std::is_unsigned_v<Int> && !text.empty() && text[0] == '-') return false;
  const auto result = std::from_chars(text.data(), text.data() + text.size(), *out);
  if (!text.empty() && result.ec == std::errc() && result.ptr == text.data() + text.size()) {
    return true;
  }
  // A whole number written as a float, `2e6` steps or `64.0`, is meant as that integer; 1.5 is not.
  double x = 0.0;
  if (!ParseDouble(node, &x) || x != std::floor(x) || std::fabs(x) > kMaxExactInteger) return false;
  if (std::is_unsigned_v<Int> && x < 0) return false;
  *out = static_cast<Int>(x);
  return true;
}

bool ParseBool(const YAML::Node& node, bool* out) {
  if (!IsPlain(node)) return false;
  return YAML::convert<bool>::decode(node, *out);
}

bool InChoices(const Binding& b, const std::string& s) {
  return b.choices.empty() || std::find(b.choices.begin(), b.choices.end(), s) != b.choices.end();
}

// One scalar element of a key's value; false when it is not of the key's (element) type or allowed.
bool ParseElement(const Binding& b, const YAML::Node& node, Value* out) {
  switch (b.kind) {
    case ValueKind::kDouble:
    case ValueKind::kDoubleList: {
      double x = 0.0;
      if (!ParseDouble(node, &x) || !b.range.Contains(x)) return false;
      *out = x;
      return true;
    }
    case ValueKind::kInt:
    case ValueKind::kIntList: {
      std::int64_t x = 0;
      if (!ParseInteger(node, &x) || x < b.int_lo || x > b.int_hi ||
          !b.range.Contains(static_cast<double>(x))) {
        return false;
      }
      *out = x;
      return true;
    }
    case ValueKind::kUInt: {
      std::uint64_t x = 0;
      if (!ParseInteger(node, &x) || !b.range.Contains(static_cast<double>(x))) return false;
      *out = x;
      return true;
    }
    case ValueKind::kBool: {
      bool x = false;
      if (!ParseBool(node, &x)) return false;
      *out = x;
      return true;
    }
    case ValueKind::kString:
    case ValueKind::kStringList:
      // Any scalar is a string (`name: 123` means "123"); null is not.
      if (!node.IsScalar() || !InChoices(b, node.Scalar())) return false;
      *out = node.Scalar();
      return true;
  }
  return false;
}

bool IsList(ValueKind kind) {
  return kind == ValueKind::kDoubleList || kind == ValueKind::kIntList ||
         kind == ValueKind::kStringList;
}

// The whole value of a key; on failure `message` says what was expected and what was written, and
// `line` (when given) becomes the line of the failing element of a list written over several lines.
bool ParseValue(const Binding& b, const YAML::Node& node, Value* out, std::string* message,
                int* line = nullptr) {
  const std::string got = "expected " + Expected(b) + ", got " + Describe(node);
  if (!IsList(b.kind)) {
    if (!node.IsScalar() || !ParseElement(b, node, out)) {
      *message = got;
      return false;
    }
    return true;
  }
  if (!node.IsSequence()) {
    *message = got;
    return false;
  }
  if (node.size() > kMaxListElements) {
    *message = got + " (more than " + std::to_string(kMaxListElements) + " elements, the limit)";
    return false;
  }
  if ((b.fixed_size > 0 && node.size() != b.fixed_size) ||
      (b.fixed_size == 0 && (node.size() < b.count.min || node.size() > b.count.max))) {
    *message = got + " (" + std::to_string(node.size()) + " elements)";
    return false;
  }
  std::vector<double> doubles;
  std::vector<std::int64_t> ints;
  std::vector<std::string> strings;
  for (std::size_t i = 0; i < node.size(); ++i) {
    Value element;
    if (!node[i].IsScalar() || !ParseElement(b, node[i], &element)) {
      *message = got + " (element " + std::to_string(i + 1) + " is " + Describe(node[i]) + ")";
      if (line != nullptr && LineOf(node[i]) > 0) *line = LineOf(node[i]);
      return false;
    }
    if (b.kind == ValueKind::kDoubleList) doubles.push_back(std::get<double>(element));
    if (b.kind == ValueKind::kIntList) ints.push_back(std::get<std::int64_t>(element));
    if (b.kind == ValueKind::kStringList) strings.push_back(std::get<std::string>(element));
  }
  if (b.kind == ValueKind::kDoubleList) *out = std::move(doubles);
  if (b.kind == ValueKind::kIntList) *out = std::move(ints);
  if (b.kind == ValueKind::kStringList) *out = std::move(strings);
  return true;
}

// ---------------------------------------------------------------------------------------------
// Suggestions

// Initials of a snake_case segment: `learning_rate` → `lr`.
std::string Initials(const std::string& segment) {
  std::string out;
  for (const auto& word : Split(segment, '_')) {
    if (!word.empty()) out += word[0];
  }
  return out;
}

int AllowedEdits(std::size_t length) {
  if (length <= kShortKeyChars) return kShortKeyEdits;
  if (length <= kMediumKeyChars) return kMediumKeyEdits;
  return kLongKeyEdits;
}

// Best candidate for a misspelt `key` among `candidates` (keys, sections and reserved words).
std::string BestSuggestion(const std::string& key, const std::vector<std::string>& candidates) {
  // 1. The whole key, a few edits away (`dqn.lrr` → `dqn.lr`).
  std::string best;
  int best_distance = AllowedEdits(key.size()) + 1;
  for (const auto& c : candidates) {
    const int d = EditDistance(key, c);
    if (d < best_distance) best_distance = d, best = c;
  }
  if (!best.empty()) return best;

  // 2. Same section, the last segment close, abbreviated or spelt out (`dqn.learning_rate` →
  // `dqn.lr`,
  //    `dqn.batch` → `dqn.batch_size`).
  const std::string parent = Parent(key);
  const std::string last = LastSegment(key);
  best_distance = AllowedEdits(last.size()) + 1;
  for (const auto& c : candidates) {
    if (Parent(c) != parent) continue;
    const std::string c_last = LastSegment(c);
    int d = EditDistance(last, c_last);
    const bool abbreviation = Initials(last) == c_last || Initials(c_last) == last;
    const bool prefix = std::min(last.size(), c_last.size()) >= kMinPrefixChars &&
                        (c_last.rfind(last, 0) == 0 || last.rfind(c_last, 0) == 0);
    if (abbreviation || prefix) d = 0;
    if (d < best_distance) best_distance = d, best = c;
  }
  if (!best.empty()) return best;

  // 3. The same last segment in another section (`limb.mass_kg` → `load.mass_kg`).
  best_distance = std::numeric_limits<int>::max();
  for (const auto& c : candidates) {
    if (c.find('.') == std::string::npos || LastSegment(c) != last) continue;
    const int d = EditDistance(key, c);
    if (d < best_distance) best_distance = d, best = c;
  }
  return best;
}

// ---------------------------------------------------------------------------------------------
// Files

struct Leaf {
  YAML::Node value;
  std::string file;
  int line = 0;
};

// Flattened keys in order of first appearance; a later Put of the same key wins.
struct LeafMap {
  std::map<std::string, Leaf> leaves;
  std::vector<std::string> order;

  void Put(const std::string& key, Leaf leaf) {
    auto it = leaves.find(key);
    if (it == leaves.end()) {
      order.push_back(key);
      leaves.emplace(key, std::move(leaf));
    } else {
      it->second = std::move(leaf);
    }
  }
  void Erase(const std::string& key) {
    if (leaves.erase(key) != 0) order.erase(std::find(order.begin(), order.end(), key));
  }
  const Leaf* Find(const std::string& key) const {
    auto it = leaves.find(key);
    return it == leaves.end() ? nullptr : &it->second;
  }
};

struct Merged {
  LeafMap values;    // dotted field keys
  LeafMap reserved;  // name, description
  LeafMap sweep;     // dotted field keys → lists
  LeafMap compare;   // compare sub-keys
  std::vector<std::string> files;
  bool too_many_files = false;  // reported once
};

}  // namespace

// ---------------------------------------------------------------------------------------------
// Public helpers

std::string ConfigIssue::ToString() const {
  std::string out = file;
  if (line > 0) out += ":" + std::to_string(line);
  out += ": ";
  if (!key.empty()) out += "key '" + key + "': ";
  return out + message;
}

namespace {
std::string JoinIssues(const std::vector<ConfigIssue>& issues) {
  std::vector<std::string> lines;
  for (const auto& issue : issues) lines.push_back(issue.ToString());
  return Join(lines, "\n");
}

// The first kMaxReportedIssues, and a line that counts the rest.
std::vector<ConfigIssue> Capped(std::vector<ConfigIssue> issues) {
  if (issues.size() <= kMaxReportedIssues) return issues;
  const std::size_t more = issues.size() - kMaxReportedIssues;
  issues.resize(kMaxReportedIssues);
  issues.push_back({issues.back().file, 0, "",
                    "and " + std::to_string(more) + " more mistakes (the first " +
                        std::to_string(kMaxReportedIssues) + " are listed)"});
  return issues;
}

std::vector<ConfigIssue> Sorted(std::vector<ConfigIssue> issues) {
  GAITLAB_DEMAND(!issues.empty());
  // Files in the order they were met, lines ascending within a file.
  std::vector<std::string> files;
  for (const auto& issue : issues) {
    if (std::find(files.begin(), files.end(), issue.file) == files.end())
      files.push_back(issue.file);
  }
  auto rank = [&files](const std::string& f) {
    return std::find(files.begin(), files.end(), f) - files.begin();
  };
  std::stable_sort(issues.begin(), issues.end(), [&](const ConfigIssue& a, const ConfigIssue& b) {
    if (a.file != b.file) return rank(a.file) < rank(b.file);
    return a.line < b.line;
  });
  return issues;
}
}  // namespace

ConfigError::ConfigError(std::vector<ConfigIssue> all)
    : std::runtime_error(""), issues(Capped(Sorted(std::move(all)))) {
  // The message needs the sorted list, which exists only once the members are built.
  static_cast<std::runtime_error&>(*this) = std::runtime_error(JoinIssues(issues));
  file = issues.front().file;
  line = issues.front().line;
  key = issues.front().key;
}

ConfigError::ConfigError(std::string file_, int line_, std::string key_, std::string message)
    : ConfigError(std::vector<ConfigIssue>{
          {std::move(file_), line_, std::move(key_), std::move(message)}}) {}

std::string UnwalkableYaml(const std::string& text) {
  try {
    return Unwalkable(YAML::Load(text));
  } catch (const YAML::Exception& e) {
    return "YAML syntax error: " + e.msg;
  }
}

int EditDistance(const std::string& a, const std::string& b) {
  // Optimal string alignment: insert, delete, substitute, swap two neighbours, each costing one.
  const std::size_t n = a.size();
  const std::size_t m = b.size();
  std::vector<std::vector<int>> d(n + 1, std::vector<int>(m + 1, 0));
  for (std::size_t i = 0; i <= n; ++i) d[i][0] = static_cast<int>(i);
  for (std::size_t j = 0; j <= m; ++j) d[0][j] = static_cast<int>(j);
  for (std::size_t i = 1; i <= n; ++i) {
    for (std::size_t j = 1; j <= m; ++j) {
      const int cost = a[i - 1] == b[j - 1] ? 0 : 1;
      d[i][j] = std::min({d[i - 1][j] + 1, d[i][j - 1] + 1, d[i - 1][j - 1] + cost});
      if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1]) {
        d[i][j] = std::min(d[i][j], d[i - 2][j - 2] + 1);
      }
    }
  }
  return d[n][m];
}

std::string FilesystemSafe(const std::string& text) {
  std::string out;
  for (const char c : text) {
    if (IsKeyChar(c) || c == '.' || c == '=' || c == ',' || c == '+' || c == '-') {
      out += c;
    } else if (c == '[' || c == ']' || c == '{' || c == '}' || c == '"' || c == '\'') {
      continue;
    } else {
      out += '_';
    }
  }
  if (out.empty() || out[0] == '.') out.insert(out.begin(), '_');
  return out;
}

std::string ListKeysText(const std::vector<KeyInfo>& keys) {
  const std::vector<std::string> header = {"key", "type", "default", "unit", "allowed", "doc"};
  std::vector<std::vector<std::string>> rows = {header};
  for (const auto& k : keys) {
    rows.push_back({k.key, k.type, k.default_value, k.unit, k.allowed, k.doc});
  }
  std::vector<std::size_t> width(header.size(), 0);
  for (const auto& row : rows) {
    for (std::size_t c = 0; c < row.size(); ++c) width[c] = std::max(width[c], row[c].size());
  }
  std::string out;
  for (const auto& row : rows) {
    std::string line;
    for (std::size_t c = 0; c < row.size(); ++c) {
      line += row[c];
      if (c + 1 < row.size()) line += std::string(width[c] - row[c].size() + 2, ' ');
    }
    out += Trim(line) + "\n";
  }
  return out;
}

std::string ListKeysMarkdown(const std::vector<KeyInfo>& keys) {
  auto cell = [](const std::string& s) {
    std::string out;
    for (const char c : s) {
      if (c == '|')
        out += "\\|";
      else
        out += c;
    }
    return out;
  };
  auto code = [&cell](const std::string& s) { return s.empty() ? "" : "`" + cell(s) + "`"; };
  auto section_of = [](const std::string& key) {
    const auto dot = key.find('.');
    return dot == std::string::npos ? std::string() : key.substr(0, dot);
  };
  // Sections in order of first appearance, top-level keys first.
  std::vector<std::string> sections = {""};
  for (const auto& k : keys) {
    const std::string top = section_of(k.key);
    if (std::find(sections.begin(), sections.end(), top) == sections.end()) sections.push_back(top);
  }
  std::string out;
  for (const auto& section : sections) {
    std::string rows;
    for (const auto& k : keys) {
      if (section_of(k.key) != section) continue;
      rows += "| " + code(k.key) + " | " + cell(k.type) + " | " + code(k.default_value) + " | " +
              cell(k.unit) + " | " + code(k.allowed) + " | " + cell(k.doc) + " |\n";
    }
    if (rows.empty()) continue;
    if (!out.empty()) out += "\n";
    out += section.empty() ? "### Top-level keys\n\n" : "### `" + section + "`\n\n";
    out += "| key | type | default | unit | allowed | doc |\n|---|---|---|---|---|---|\n" + rows;
  }
  return out;
}

// ---------------------------------------------------------------------------------------------
// The core

namespace internal {

struct SchemaCore::Impl {
  using Issues = std::vector<ConfigIssue>;

  static bool IsSection(const SchemaCore& core, const std::string& prefix) {
    const std::string with_dot = prefix + ".";
    auto it = core.index_.lower_bound(with_dot);
    return it != core.index_.end() && it->first.rfind(with_dot, 0) == 0;
  }

  static std::string UnknownMessage(const SchemaCore& core, const std::string& key,
                                    const Issues& issues) {
    if (const auto it = core.renamed_.find(key); it != core.renamed_.end()) {
      return "unknown key: it was renamed, did you mean '" + it->second + "'?";
    }
    if (const auto it = core.retired_.find(key); it != core.retired_.end()) {
      return "retired key: it no longer acts (" + it->second + ")";
    }
    // Past the report's limit the message is not shown: skip the search for a suggestion.
    if (issues.size() >= kMaxReportedIssues) return "unknown key";
    const std::string suggestion = core.Suggest(key);
    return suggestion.empty() ? "unknown key" : "unknown key, did you mean '" + suggestion + "'?";
  }

  // Flattens `node` (found at dotted `prefix`, written at file:line) into field leaves of `out`.
  // `seen` catches a key given twice within one file or one override.
  static void Flatten(const SchemaCore& core, const YAML::Node& node, const std::string& prefix,
                      const std::string& file, int line, LeafMap* out,
                      std::map<std::string, int>* seen, Issues* issues) {
    if (prefix == kSuite) {
      // Taken whole (a later file's suite replaces an earlier one's) and read by ReadSuite.
      out->Put(prefix, Leaf{node, file, line});
      return;
    }
    const auto binding = core.index_.find(prefix);
    if (node.IsMap()) {
      if (binding != core.index_.end()) {
        issues->push_back(
            {file, line, prefix,
             "expected " + Expected(core.bindings_[binding->second]) + ", got a mapping"});
        return;
      }
      if (!prefix.empty() && !IsSection(core, prefix)) {
        issues->push_back({file, line, prefix, UnknownMessage(core, prefix, *issues)});
        return;
      }
      for (const auto& entry : node) {
        const int entry_line = LineOf(entry.first);
        if (!entry.first.IsScalar() || entry.first.Scalar().empty()) {
          issues->push_back({file, entry_line, prefix, "expected a key name"});
          continue;
        }
        const std::string key =
            prefix.empty() ? entry.first.Scalar() : prefix + "." + entry.first.Scalar();
        Flatten(core, entry.second, key, file, entry_line, out, seen, issues);
      }
      return;
    }
    if (binding == core.index_.end() && core.retired_.count(prefix) != 0) {
      out->Put(prefix, Leaf{node, file, line});  // ignored, with a warning, by Load
      return;
    }
    if (binding == core.index_.end()) {
      if (IsSection(core, prefix)) {
        // `dqn:` with nothing under it is an empty section, not a mistake.
        if (node.IsNull()) return;
        issues->push_back({file, line, prefix,
                           "is a section: expected a mapping of its keys, got " + Describe(node)});
      } else {
        issues->push_back({file, line, prefix, UnknownMessage(core, prefix, *issues)});
      }
      return;
    }
    if (auto [it, inserted] = seen->emplace(prefix, line); !inserted) {
      issues->push_back(
          {file, line, prefix, "given twice (first at line " + std::to_string(it->second) + ")"});
      return;
    }
    out->Put(prefix, Leaf{node, file, line});
  }

  // A sweep mapping: dotted key → list, possibly nested (`sweep: {load: {mass_kg: [3, 7]}}`).
  static void FlattenSweep(const SchemaCore& core, const YAML::Node& node,
                           const std::string& prefix, const std::string& file, int line,
                           LeafMap* out, Issues* issues) {
    if (node.IsMap() && core.index_.count(prefix) == 0) {
      for (const auto& entry : node) {
        if (!entry.first.IsScalar()) {
          issues->push_back({file, LineOf(entry.first), kSweep, "expected a key name"});
          continue;
        }
        const std::string key =
            prefix.empty() ? entry.first.Scalar() : prefix + "." + entry.first.Scalar();
        FlattenSweep(core, entry.second, key, file, LineOf(entry.first), out, issues);
      }
      return;
    }
    if (prefix.empty()) {
      issues->push_back({file, line, kSweep, "expected a mapping of key → list of values"});
      return;
    }
    out->Put(prefix, Leaf{node, file, line});
  }

  static void FlattenCompare(const YAML::Node& node, const std::string& file, int line,
                             LeafMap* out, Issues* issues) {
    if (node.IsNull()) return;
    if (!node.IsMap()) {
      issues->push_back({file, line, kCompare, "expected a mapping, got " + Describe(node)});
      return;
    }
    for (const auto& entry : node) {
      if (!entry.first.IsScalar()) {
        issues->push_back({file, LineOf(entry.first), kCompare, "expected a key name"});
        continue;
      }
      out->Put(entry.first.Scalar(), Leaf{entry.second, file, LineOf(entry.first)});
    }
  }

  // Reads one file and, depth-first, the files it extends, into `merged` (later wins).
  static void ReadFile(const SchemaCore& core, const fs::path& path, const std::string& display,
                       std::vector<fs::path>* stack, Merged* merged, Issues* issues) {
    if (merged->files.size() >= kMaxExtendsFiles || stack->size() > kMaxExtendsDepth) {
      if (!std::exchange(merged->too_many_files, true)) {
        issues->push_back({display, 0, kExtends,
                           "too many files: a load reads at most " +
                               std::to_string(kMaxExtendsFiles) + " files, nested at most " +
                               std::to_string(kMaxExtendsDepth) + " deep"});
      }
      return;
    }
    std::string text;
    try {
      text = base::ReadFileBounded(path, kMaxExperimentFileBytes, "experiment file");
    } catch (const base::FileError& e) {
      issues->push_back({display, 0, "", "cannot read the file: " + e.reason()});
      return;
    }
    YAML::Node root;
    try {
      root = YAML::Load(text);
    } catch (const YAML::Exception& e) {
      issues->push_back(
          {display, e.mark.line < 0 ? 0 : e.mark.line + 1, "", "YAML syntax error: " + e.msg});
      return;
    }
    if (const std::string reason = Unwalkable(root); !reason.empty()) {
      issues->push_back({display, 0, "", "the file has " + reason});
      return;
    }
    merged->files.push_back(display);
    if (root.IsNull()) return;  // an empty file: every key at its default
    if (!root.IsMap()) {
      issues->push_back({display, LineOf(root), "",
                         "expected a mapping of keys at the top level, got " + Describe(root)});
      return;
    }

    // Bases first, so that this file's keys win.
    if (const YAML::Node extends = root[kExtends]) {
      std::vector<YAML::Node> bases;
      if (extends.IsScalar()) {
        bases.push_back(extends);
      } else if (extends.IsSequence()) {
        for (const auto& base : extends) bases.push_back(base);
      }
      if (bases.empty() || !std::all_of(bases.begin(), bases.end(),
                                        [](const YAML::Node& b) { return b.IsScalar(); })) {
        issues->push_back({display, LineOf(extends), kExtends,
                           "expected a path or a list of paths, got " + Describe(extends)});
        bases.clear();
      }
      for (const auto& base : bases) {
        const fs::path base_path = path.parent_path() / base.Scalar();
        const std::string base_display =
            (fs::path(display).parent_path() / base.Scalar()).lexically_normal().string();
        std::error_code ec;
        const fs::path canonical = fs::weakly_canonical(base_path, ec);
        if (std::find(stack->begin(), stack->end(), canonical) != stack->end()) {
          std::vector<std::string> chain;
          for (const auto& p : *stack) chain.push_back(p.filename().string());
          chain.push_back(canonical.filename().string());
          issues->push_back(
              {display, LineOf(base), kExtends, "extends cycle: " + Join(chain, " -> ")});
          continue;
        }
        if (!fs::is_regular_file(base_path, ec)) {
          issues->push_back({display, LineOf(base), kExtends,
                             "cannot open '" + base.Scalar() + "' (looked for " +
                                 base_path.lexically_normal().string() + ")"});
          continue;
        }
        stack->push_back(canonical);
        ReadFile(core, base_path, base_display, stack, merged, issues);
        stack->pop_back();
      }
    }

    std::map<std::string, int> seen;
    for (const auto& entry : root) {
      const int line = LineOf(entry.first);
      const std::string key = entry.first.IsScalar() ? entry.first.Scalar() : "";
      if (key == kExtends) continue;
      if (key == kName || key == kDescription) {
        // A base is shared by many experiments: its name would send them all to one run folder.
        const bool is_main_file = stack->size() == 1;
        if (is_main_file) merged->reserved.Put(key, Leaf{entry.second, display, line});
      } else if (key == kSweep) {
        if (!entry.second.IsNull()) {
          FlattenSweep(core, entry.second, "", display, line, &merged->sweep, issues);
        }
      } else if (key == kCompare) {
        FlattenCompare(entry.second, display, line, &merged->compare, issues);
      } else if (key.empty()) {
        issues->push_back({display, line, "", "expected a key name"});
      } else {
        Flatten(core, entry.second, key, display, line, &merged->values, &seen, issues);
      }
    }
  }

  // `KEY=VALUE` overrides, applied over the merged files. Returns the field keys they set.
  static std::set<std::string> ApplyOverrides(const SchemaCore& core,
                                              const std::vector<std::string>& overrides,
                                              Merged* merged, Issues* issues) {
    std::set<std::string> set_keys;
    for (const auto& text : overrides) {
      const auto eq = text.find('=');
      if (eq == std::string::npos) {
        issues->push_back({kOverrideFile, 0, Trim(text), "expected KEY=VALUE, got '" + text + "'"});
        continue;
      }
      const std::string key = Trim(text.substr(0, eq));
      const std::string value_text = text.substr(eq + 1);
      if (key.empty()) {
        issues->push_back({kOverrideFile, 0, "", "expected KEY=VALUE, got '" + text + "'"});
        continue;
      }
      YAML::Node value;
      try {
        // An empty VALUE is an empty string, not YAML's null: `--set run.tag=` clears a tag.
        value = Trim(value_text).empty() ? YAML::Node(std::string()) : YAML::Load(value_text);
      } catch (const YAML::Exception& e) {
        issues->push_back({kOverrideFile, 0, key, "VALUE is not valid YAML: " + e.msg});
        continue;
      }
      if (const std::string reason = Unwalkable(value); !reason.empty()) {
        issues->push_back({kOverrideFile, 0, key, "VALUE has " + reason});
        continue;
      }
      if (key == kExtends) {
        issues->push_back({kOverrideFile, 0, key, "cannot be set from the command line"});
      } else if (key == kName || key == kDescription) {
        merged->reserved.Put(key, Leaf{value, kOverrideFile, 0});
      } else if (key.rfind(std::string(kSweep) + ".", 0) == 0) {
        merged->sweep.Put(key.substr(std::string(kSweep).size() + 1),
                          Leaf{value, kOverrideFile, 0});
      } else if (key.rfind(std::string(kCompare) + ".", 0) == 0) {
        merged->compare.Put(key.substr(std::string(kCompare).size() + 1),
                            Leaf{value, kOverrideFile, 0});
      } else {
        LeafMap added;
        std::map<std::string, int> seen;
        Flatten(core, value, key, kOverrideFile, 0, &added, &seen, issues);
        for (const auto& k : added.order) {
          // Checked here too, so that mistakes are reported in command-line order.
          const Leaf& leaf = added.leaves.at(k);
          Value parsed;
          std::string message;
          if (k != kSuite && core.retired_.count(k) == 0 &&
              !ParseValue(core.bindings_[core.index_.at(k)], leaf.value, &parsed, &message)) {
            issues->push_back({kOverrideFile, 0, k, message});
          }
          merged->values.Put(k, leaf);
          set_keys.insert(k);
        }
      }
    }
    return set_keys;
  }

  using Locator = std::function<ConfigIssue(const std::vector<std::string>& keys)>;

  // Runs every Validate() rule on `root`; a broken rule becomes an issue that `locate` places at
  // the key of the field it is about.
  static void RunValidator(const SchemaCore& core, const void* root, const std::string& context,
                           const Locator& locate, Issues* issues) {
    const std::optional<RuleFailure> failure = core.ops_.check_rules(root);
    if (!failure) return;
    ConfigIssue issue = locate({failure->key});
    issue.key = failure->key;
    issue.message = context + "expected " + failure->expected +
                    (failure->element.empty() ? "" : " for element " + failure->element) +
                    ", got " + failure->value;
    issues->push_back(std::move(issue));
  }

  // Expands and checks the sweep grid; every variant is applied to a copy of `root` and validated.
  static std::vector<SweepVariant> ExpandSweep(const SchemaCore& core, const void* root,
                                               const Merged& merged, Issues* issues) {
    struct Axis {
      std::string key;
      const Binding* binding;
      std::vector<Value> values;
    };
    std::vector<Axis> axes;
    for (const auto& key : merged.sweep.order) {
      const Leaf& leaf = merged.sweep.leaves.at(key);
      const auto it = core.index_.find(key);
      if (it == core.index_.end()) {
        issues->push_back(
            {leaf.file, leaf.line, key, "cannot sweep: " + UnknownMessage(core, key, *issues)});
        continue;
      }
      const Binding& b = core.bindings_[it->second];
      if (!leaf.value.IsSequence() || leaf.value.size() == 0) {
        issues->push_back(
            {leaf.file, leaf.line, key,
             "expected a non-empty list of values to sweep, got " + Describe(leaf.value)});
        continue;
      }
      Axis axis{key, &b, {}};
      for (const auto& element : leaf.value) {
        Value v;
        std::string message;
        if (!ParseValue(b, element, &v, &message)) {
          const int line = leaf.file == kOverrideFile ? 0 : LineOf(element);
          issues->push_back({leaf.file, line, key, "sweep value: " + message});
          continue;
        }
        axis.values.push_back(std::move(v));
      }
      axes.push_back(std::move(axis));
    }
    if (axes.empty() || !issues->empty()) return {};

    std::size_t count = 1;
    for (const auto& axis : axes) {
      if (count > kMaxSweepVariants / axis.values.size()) {
        const Leaf& leaf = merged.sweep.leaves.at(axes.front().key);
        issues->push_back(
            {leaf.file, leaf.line, kSweep,
             "the grid has more than " + std::to_string(kMaxSweepVariants) + " variants"});
        return {};
      }
      count *= axis.values.size();
    }

    std::vector<SweepVariant> grid;
    std::set<std::string> names;
    std::size_t failing = 0;
    for (std::size_t flat = 0; flat < count; ++flat) {
      // Row-major: the last axis varies fastest.
      std::vector<std::size_t> pick(axes.size());
      std::size_t rest = flat;
      for (std::size_t a = axes.size(); a-- > 0;) {
        pick[a] = rest % axes[a].values.size();
        rest /= axes[a].values.size();
      }
      SweepVariant variant;
      std::vector<std::string> parts;
      std::shared_ptr<void> copy = core.ops_.clone(root);
      for (std::size_t a = 0; a < axes.size(); ++a) {
        const Value& v = axes[a].values[pick[a]];
        variant.assignments.push_back({axes[a].key, FormatValue(v)});
        // `[64, 64]` reads as `64_64` in a folder name.
        const std::string text = FormatValue(v);
        std::string shown;
        for (std::size_t i = 0; i < text.size(); ++i) {
          if (text[i] == ',') {
            shown += '_';
            if (i + 1 < text.size() && text[i + 1] == ' ') ++i;  // the list separator's space
          } else {
            shown += text[i];
          }
        }
        parts.push_back(axes[a].key + "=" + FilesystemSafe(shown));
        axes[a].binding->set(copy.get(), v);
      }
      variant.name = UniqueName(FilesystemSafe(Join(parts, ",")), &names);

      const std::size_t before = issues->size();
      RunValidator(
          core, copy.get(), "sweep variant '" + variant.name + "': ",
          [&](const std::vector<std::string>& keys) { return Locate(merged, keys, true); }, issues);
      if (issues->size() > before && ++failing > kMaxReportedVariantIssues) {
        issues->pop_back();
      }
      grid.push_back(std::move(variant));
    }
    if (failing > kMaxReportedVariantIssues) {
      const Leaf& leaf = merged.sweep.leaves.at(axes.front().key);
      issues->push_back({leaf.file, leaf.line, kSweep,
                         std::to_string(failing - kMaxReportedVariantIssues) +
                             " more sweep variants fail validation"});
    }
    return grid;
  }

  // The test suite: condition name → a mapping of key overrides (nested or dotted), each parsed
  // like a key and applied to a copy of `root`, whose rules must then hold.
  static std::vector<SweepVariant> ReadSuite(const SchemaCore& core, const void* root,
                                             const Leaf& leaf, Issues* issues) {
    std::vector<SweepVariant> suite;
    if (leaf.value.IsNull()) return suite;
    if (!leaf.value.IsMap()) {
      issues->push_back(
          {leaf.file, leaf.line, kSuite,
           "expected a mapping of condition name → key overrides, got " + Describe(leaf.value)});
      return suite;
    }
    std::set<std::string> names;
    for (const auto& entry : leaf.value) {
      const int line = leaf.file == kOverrideFile ? 0 : LineOf(entry.first);
      const std::string name = entry.first.IsScalar() ? entry.first.Scalar() : "";
      if (!ValidName(name) || !names.insert(name).second) {
        issues->push_back({leaf.file, line, kSuite,
                           "expected a distinct condition name of letters, digits, '.', '_' and "
                           "'-', got " +
                               Describe(entry.first)});
        continue;
      }
      SweepVariant condition{name, {}};
      if (!entry.second.IsNull()) {
        if (!entry.second.IsMap()) {
          issues->push_back({leaf.file, line, std::string(kSuite) + "." + name,
                             "expected a mapping of key overrides, got " + Describe(entry.second)});
          continue;
        }
        LeafMap overrides;
        std::map<std::string, int> seen;
        for (const auto& o : entry.second) {
          if (!o.first.IsScalar() || o.first.Scalar().empty()) continue;
          if (std::find(kReserved.begin(), kReserved.end(), o.first.Scalar()) != kReserved.end()) {
            issues->push_back({leaf.file, leaf.file == kOverrideFile ? 0 : LineOf(o.first),
                               std::string(kSuite) + "." + name + "." + o.first.Scalar(),
                               "suite condition '" + name + "': '" + o.first.Scalar() +
                                   "' belongs to the experiment, not to a condition (a "
                                   "condition sets keys of --list-keys; its name is its key "
                                   "under eval.suite)"});
            continue;
          }
          Flatten(core, o.second, o.first.Scalar(), leaf.file,
                  leaf.file == kOverrideFile ? 0 : LineOf(o.first), &overrides, &seen, issues);
        }
        for (const auto& key : overrides.order) {
          const Leaf& o = overrides.leaves.at(key);
          if (key == kSuite) continue;
          Value value;
          std::string message;
          if (!ParseValue(core.bindings_[core.index_.at(key)], o.value, &value, &message)) {
            issues->push_back({o.file, o.line, key, "suite condition '" + name + "': " + message});
            continue;
          }
          condition.assignments.push_back({key, FormatValue(value)});
        }
      }
      std::shared_ptr<void> copy = core.ops_.clone(root);
      for (const Assignment& a : condition.assignments) {
        core.bindings_[core.index_.at(a.key)].set(copy.get(), ParsedValue(core, a.key, a.value));
      }
      RunValidator(
          core, copy.get(), "suite condition '" + name + "': ",
          [&](const std::vector<std::string>& keys) {
            return ConfigIssue{leaf.file, line, keys.empty() ? "" : keys.front(), ""};
          },
          issues);
      suite.push_back(std::move(condition));
    }
    return suite;
  }

  // A value this schema formatted, parsed back (it is known to parse).
  static Value ParsedValue(const SchemaCore& core, const std::string& key,
                           const std::string& text) {
    Value value;
    std::string message;
    const bool ok =
        ParseValue(core.bindings_[core.index_.at(key)], YAML::Load(text), &value, &message);
    GAITLAB_DEMAND(ok && "a formatted value parses back");
    (void)ok;
    return value;
  }

  static std::string UniqueName(std::string name, std::set<std::string>* names) {
    if (name.size() > kMaxVariantNameChars) {
      std::uint64_t hash = kFnvOffset;
      for (const char c : name) hash = (hash ^ static_cast<unsigned char>(c)) * kFnvPrime;
      constexpr char kHexDigits[] = "0123456789abcdef";
      std::string suffix = "-";
      for (int shift = 60; shift >= 0; shift -= 4) suffix += kHexDigits[(hash >> shift) & 0xf];
      name = name.substr(0, kMaxVariantNameChars - suffix.size()) + suffix;
    }
    std::string unique = name;
    for (int n = 2; names->count(unique) != 0; ++n) unique = name + "-" + std::to_string(n);
    names->insert(unique);
    return unique;
  }

  // Where the first of `keys` that a sweep (when `sweep`), a file or an override set was written;
  // the main file when none was written anywhere.
  static ConfigIssue Locate(const Merged& merged, const std::vector<std::string>& keys,
                            bool sweep) {
    if (sweep) {
      for (const auto& key : keys) {
        if (const Leaf* leaf = merged.sweep.Find(key)) return {leaf->file, leaf->line, key, ""};
      }
    }
    for (const auto& key : keys) {
      if (const Leaf* leaf = merged.values.Find(key)) return {leaf->file, leaf->line, key, ""};
    }
    const std::string file = merged.files.empty() ? kOverrideFile : merged.files.front();
    return {file, 0, keys.empty() ? "" : keys.front(), ""};
  }

  static std::string ScalarText(const Leaf& leaf, const std::string& key, Issues* issues) {
    if (!leaf.value.IsScalar()) {
      issues->push_back(
          {leaf.file, leaf.line, key, "expected a string, got " + Describe(leaf.value)});
      return "";
    }
    return leaf.value.Scalar();
  }

  static bool ValidName(const std::string& name) {
    return !name.empty() && name[0] != '.' && std::all_of(name.begin(), name.end(), [](char c) {
      return IsKeyChar(c) || c == '.' || c == '-';
    });
  }
  // A run's name: an experiment's, or a sweep member's EXPERIMENT/VARIANT (config.yaml of
  // runs/robust/seed=101 names itself robust/seed=101). Each part is a folder name as
  // FilesystemSafe makes them: never empty, never starting with '.'.
  static bool ValidRunName(const std::string& name) {
    for (const std::string& part : Split(name, '/')) {
      if (part.empty() || part[0] == '.' || FilesystemSafe(part) != part) return false;
    }
    return true;
  }
};

void SchemaCore::AddBinding(Binding binding) {
  GAITLAB_DEMAND(!binding.key.empty());
  GAITLAB_DEMAND(index_.count(binding.key) == 0 && "a key is bound twice");
  GAITLAB_DEMAND(std::find(kReserved.begin(), kReserved.end(), Split(binding.key, '.').front()) ==
                     kReserved.end() &&
                 "a key's first segment is a reserved word");
  GAITLAB_DEMAND(std::all_of(binding.key.begin(), binding.key.end(),
                             [](char c) { return IsKeyChar(c) || c == '.'; }) &&
                 binding.key.find("..") == std::string::npos && binding.key.back() != '.' &&
                 "keys are dotted snake_case names");
  // A key cannot also be a section: `dqn` and `dqn.lr` cannot both be keys, in either order.
  GAITLAB_DEMAND(!IsSection(binding.key) && "a key is also the section of another key");
  for (std::string p = Parent(binding.key); !p.empty(); p = Parent(p)) {
    GAITLAB_DEMAND(index_.count(p) == 0 && "a key is also the section of another key");
  }
  GAITLAB_DEMAND(binding.get && binding.set);
  index_.emplace(binding.key, bindings_.size());
  bindings_.push_back(std::move(binding));
}

void SchemaCore::AddRename(std::string old_key, std::string new_key) {
  GAITLAB_DEMAND(index_.count(new_key) != 0 && "a key is renamed to a key that does not exist");
  GAITLAB_DEMAND(index_.count(old_key) == 0 && "a renamed key is still a key");
  renamed_.emplace(std::move(old_key), std::move(new_key));
}

void SchemaCore::AddRetired(std::string old_key, std::string instead) {
  GAITLAB_DEMAND(index_.count(old_key) == 0 && "a retired key is still a key");
  GAITLAB_DEMAND(!IsSection(old_key) && "a retired key is still a section");
  retired_.emplace(std::move(old_key), std::move(instead));
}

bool SchemaCore::IsSection(const std::string& prefix) const {
  return Impl::IsSection(*this, prefix);
}

std::string SchemaCore::Suggest(const std::string& key) const {
  if (const auto it = renamed_.find(key); it != renamed_.end()) return it->second;
  std::vector<std::string> candidates;
  std::set<std::string> sections;
  for (const auto& b : bindings_) {
    candidates.push_back(b.key);
    for (std::string p = Parent(b.key); !p.empty(); p = Parent(p)) sections.insert(p);
  }
  candidates.insert(candidates.end(), sections.begin(), sections.end());
  if (key.find('.') == std::string::npos) {
    candidates.insert(candidates.end(), kReserved.begin(), kReserved.end());
  }
  return BestSuggestion(key, candidates);
}

ExperimentInfo SchemaCore::Load(void* root, const std::string& path,
                                const std::vector<std::string>& overrides) const {
  Impl::Issues issues;
  Merged merged;
  if (!path.empty()) {
    std::vector<fs::path> stack;
    std::error_code ec;
    stack.push_back(fs::weakly_canonical(path, ec));
    Impl::ReadFile(*this, path, path, &stack, &merged, &issues);
    if (merged.files.empty()) throw ConfigError(issues);  // the main file itself is unreadable
  }
  const std::set<std::string> overridden = Impl::ApplyOverrides(*this, overrides, &merged, &issues);
  for (const auto& key : overridden) merged.sweep.Erase(key);  // the command line wins
  std::optional<Leaf> suite;
  if (const Leaf* leaf = merged.values.Find(kSuite)) {
    suite = *leaf;
    merged.values.Erase(kSuite);
  }

  // Every field leaf, checked and applied; a retired key's value is ignored.
  ExperimentInfo info;
  for (const auto& key : merged.values.order) {
    const Leaf& leaf = merged.values.leaves.at(key);
    if (const auto retired = retired_.find(key); retired != retired_.end()) {
      const std::string where =
          leaf.file == kOverrideFile ? leaf.file : leaf.file + ":" + std::to_string(leaf.line);
      info.warnings.push_back(where + ": " + key + " is retired and ignored: " + retired->second);
      continue;
    }
    const Binding& b = bindings_[index_.at(key)];
    Value value;
    std::string message;
    int line = leaf.line;
    if (!ParseValue(b, leaf.value, &value, &message, &line)) {
      // Overrides were reported by ApplyOverrides already.
      if (leaf.file != kOverrideFile) issues.push_back({leaf.file, line, key, message});
      continue;
    }
    b.set(root, value);
  }

  info.files = merged.files;
  info.name = path.empty() ? kDefaultName : FilesystemSafe(fs::path(path).stem().string());
  if (const Leaf* leaf = merged.reserved.Find(kName)) {
    const std::string name = Impl::ScalarText(*leaf, kName, &issues);
    if (leaf->value.IsScalar() && !Impl::ValidRunName(name)) {
      issues.push_back({leaf->file, leaf->line, kName,
                        "expected a name of letters, digits, '.', '_', '-', '=', ',' and '+' not "
                        "starting with '.' (a sweep member's: NAME/VARIANT), got " +
                            Describe(leaf->value)});
    }
    info.name = name;
  }
  if (const Leaf* leaf = merged.reserved.Find(kDescription)) {
    info.description = Impl::ScalarText(*leaf, kDescription, &issues);
  }
  for (const auto& key : merged.compare.order) {
    const Leaf& leaf = merged.compare.leaves.at(key);
    CompareField field{{}, leaf.value.IsSequence(), leaf.file, leaf.line};
    bool ok = leaf.value.IsScalar() || leaf.value.IsSequence();
    if (leaf.value.IsScalar()) field.values.push_back(leaf.value.Scalar());
    if (leaf.value.IsSequence()) {
      for (const auto& element : leaf.value) {
        ok = ok && element.IsScalar();
        if (element.IsScalar()) field.values.push_back(element.Scalar());
      }
    }
    if (!ok) {
      issues.push_back({leaf.file, leaf.line, std::string(kCompare) + "." + key,
                        "expected a string or a list of strings, got " + Describe(leaf.value)});
      continue;
    }
    info.compare.emplace(key, std::move(field));
  }

  // Cross-field rules only make sense once every key parsed.
  if (issues.empty()) {
    Impl::RunValidator(
        *this, root, "",
        [&](const std::vector<std::string>& keys) { return Impl::Locate(merged, keys, false); },
        &issues);
  }
  if (issues.empty()) info.sweep = Impl::ExpandSweep(*this, root, merged, &issues);
  if (issues.empty() && suite) info.suite = Impl::ReadSuite(*this, root, *suite, &issues);
  if (!issues.empty()) throw ConfigError(std::move(issues));
  return info;
}

void SchemaCore::Apply(void* root, const std::vector<Assignment>& assignments,
                       const std::string& source) const {
  Impl::Issues issues;
  std::vector<std::pair<const Binding*, Value>> parsed;
  for (const auto& a : assignments) {
    const auto it = index_.find(a.key);
    if (it == index_.end()) {
      issues.push_back({source, 0, a.key, Impl::UnknownMessage(*this, a.key, issues)});
      continue;
    }
    const Binding& b = bindings_[it->second];
    YAML::Node node;
    try {
      node = a.value.empty() ? YAML::Node(std::string()) : YAML::Load(a.value);
    } catch (const YAML::Exception& e) {
      issues.push_back({source, 0, a.key, "value is not valid YAML: " + e.msg});
      continue;
    }
    Value value;
    std::string message;
    if (!ParseValue(b, node, &value, &message)) {
      issues.push_back({source, 0, a.key, message});
      continue;
    }
    parsed.emplace_back(&b, std::move(value));
  }
  if (!issues.empty()) throw ConfigError(std::move(issues));

  // Validate a copy so that a failing assignment leaves `root` as it was.
  std::shared_ptr<void> copy = ops_.clone(root);
  for (const auto& [b, value] : parsed) b->set(copy.get(), value);
  Impl::RunValidator(
      *this, copy.get(), "",
      [&](const std::vector<std::string>& keys) {
        return ConfigIssue{source, 0, keys.empty() ? "" : keys.front(), ""};
      },
      &issues);
  if (!issues.empty()) throw ConfigError(std::move(issues));
  for (const auto& [b, value] : parsed) b->set(root, value);
}

std::vector<KeyInfo> SchemaCore::Keys(const void* defaults) const {
  std::vector<KeyInfo> keys;
  for (const auto& b : bindings_) {
    keys.push_back(
        {b.key, TypeName(b), FormatValue(b.get(defaults)), b.unit, AllowedText(b), b.doc});
  }
  return keys;
}

std::string SchemaCore::Emit(const void* root, const std::string& name,
                             const std::string& description,
                             const std::vector<SweepVariant>& suite) const {
  // Group keys by section in order of first appearance, so `a.x, b.y, a.z` nests as a: {x, z}, b:
  // {y}.
  struct Node {
    std::vector<std::string> children;  // segment names in order
    std::map<std::string, Node> sub;
    const Binding* binding = nullptr;
  };
  Node tree;
  for (const auto& b : bindings_) {
    Node* node = &tree;
    for (const auto& segment : Split(b.key, '.')) {
      if (node->sub.count(segment) == 0) node->children.push_back(segment);
      node = &node->sub[segment];
    }
    node->binding = &b;
  }
  std::string out = "# Resolved experiment: every key with the value this run used.\n";
  if (!name.empty()) out += std::string(kName) + ": " + QuoteString(name) + "\n";
  if (!description.empty())
    out += std::string(kDescription) + ": " + QuoteString(description) + "\n";
  std::function<void(const Node&, int)> emit = [&](const Node& node, int depth) {
    for (const auto& segment : node.children) {
      const Node& child = node.sub.at(segment);
      const std::string indent(2 * depth, ' ');
      if (child.binding != nullptr) {
        out += indent + segment + ": " + FormatValue(child.binding->get(root)) + "\n";
      } else {
        out += indent + segment + ":\n";
        emit(child, depth + 1);
      }
    }
  };
  emit(tree, 0);
  if (!suite.empty()) {
    out += std::string(kSuite) + ":\n";
    for (const SweepVariant& condition : suite) {
      std::vector<std::string> parts;
      for (const Assignment& a : condition.assignments) parts.push_back(a.key + ": " + a.value);
      out += "  " + condition.name + ": {" + Join(parts, ", ") + "}\n";
    }
  }
  return out;
}

}  // namespace internal
}  // namespace app::schema
