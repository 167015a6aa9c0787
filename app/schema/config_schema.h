#pragma once
/// Experiment files (docs/design.md §7): a root config struct whose fields every module's config
/// struct declares once (base/fields.h), read from YAML.
///
/// The schema visits the root's Describe and binds every field it declares to its dotted key:
///
///     struct Root {
///       agent::DqnConfig dqn;
///       template <class V> void Describe(V& v) { v.Section("dqn", dqn); }
///     };
///     app::Schema<Root> schema;
///     auto loaded = schema.Load("experiments/quickstart.yaml", {"dqn.lr=3e-4"});
///
/// An experiment file is a YAML mapping; nested mappings flatten to dotted keys (`dqn: {lr: 3e-4}`
/// is `dqn.lr`, and so is a top-level `dqn.lr: 3e-4`). Reserved top-level keys: `extends` (a path
/// or a list of paths relative to the file, merged depth-first, the extending file winning),
/// `name`, `description`, `sweep` (dotted key → list of values; the Cartesian product is a grid of
/// variants), `compare` (a mapping of strings or lists of strings, returned as plain data) and the
/// dotted `eval.suite` (condition name → a mapping of key overrides).
/// Every value is checked against its field's Describe spec as it is parsed; then every Validate()
/// rule of the root and its sections runs, and a broken rule names the key of the field it is
/// about. Every mistake in a file is collected and reported together in one ConfigError, one line
/// per mistake: `FILE:LINE: key 'K': expected ..., got ...`.
///
/// The logic lives in config_schema.cpp behind a type-erased core; this header only turns the
/// visited fields into erased get/set functions. yaml-cpp stays out of it.

#include <array>
#include <cstdint>
#include <functional>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <variant>
#include <vector>

#include "base/demand.h"
#include "base/fields.h"

namespace app::schema {

using base::Range;

/// The loader's limits. An input beyond one is refused with a message that names the limit, so no
/// file (an alias bomb, an extends fan-out, a FIFO, a device) makes a load slow or large.
inline constexpr std::uint64_t kMaxExperimentFileBytes = std::uint64_t{1} << 20;
/// Files one load reads (the main file and every base), and how deep `extends` may nest.
inline constexpr std::size_t kMaxExtendsFiles = 64;
inline constexpr std::size_t kMaxExtendsDepth = 16;
/// Nodes of one file or `--set` value with YAML aliases expanded.
inline constexpr std::size_t kMaxYamlNodes = 100'000;
/// Elements of one list value.
inline constexpr std::size_t kMaxListElements = 10'000;
/// Variants of one sweep grid.
inline constexpr std::size_t kMaxSweepVariants = 10'000;
/// Mistakes one error lists (the rest are counted).
inline constexpr std::size_t kMaxReportedIssues = 50;

/// One mistake in an experiment file or a `--set` override.
struct ConfigIssue {
  std::string file;  ///< the file, or `--set` for a command-line override
  int line = 0;      ///< 1-based line in `file`, 0 if unknown
  std::string key;   ///< the dotted key concerned, empty if none (a missing file, a syntax error)
  std::string message;  ///< what was expected and what was found

  /// `FILE:LINE: key 'K': MESSAGE` (the line and key parts left out when unknown).
  std::string ToString() const;
};

/// A user's config mistake (exit code 2 in `app/main.cpp`). Carries every mistake found in one
/// load; `file`, `line` and `key` are those of the first one, `what()` lists them all, one per
/// line.
struct ConfigError : std::runtime_error {
  explicit ConfigError(std::vector<ConfigIssue> issues);
  ConfigError(std::string file, int line, std::string key, std::string message);

  std::string file;
  int line = 0;
  std::string key;
  std::vector<ConfigIssue> issues;  ///< all mistakes, sorted by file and line; never empty
};

/// One row of `--list-keys` and of docs/experiment-files.md.
struct KeyInfo {
  std::string key;            ///< dotted key, `dqn.lr`
  std::string type;           ///< `number`, `integer`, `bool`, `string`, `list of 3 numbers`, ...
  std::string default_value;  ///< the default, as YAML (flow style)
  std::string unit;           ///< SI unit, `1` for dimensionless, empty when not a quantity
  std::string allowed;  ///< `(0, 1]`, `fused | force`, or empty when anything of the type goes
  std::string doc;      ///< one line of documentation
};

/// One key = value of a sweep variant or an override, the value as YAML text (`0.5`, `[64, 64]`).
struct Assignment {
  std::string key;
  std::string value;

  bool operator==(const Assignment&) const = default;
};

/// One point of a sweep grid.
struct SweepVariant {
  /// Filesystem-safe short name, `load.mass_kg=3,seed=1`, unique within the grid.
  std::string name;
  /// The swept keys in the order the sweep lists them.
  std::vector<Assignment> assignments;
};

/// One entry of the `compare:` mapping, returned as plain data for the integrator to interpret.
struct CompareField {
  std::vector<std::string> values;  ///< the scalar (one element) or the list's elements
  bool is_list = false;             ///< written as a YAML list
  std::string file;                 ///< where it was written, for the integrator's own errors
  int line = 0;
};

/// What an experiment file says besides the config struct's fields.
struct ExperimentInfo {
  /// `name:` of the main file or `--set name=...` (a base's name is ignored: bases are shared),
  /// else the main file's stem. Letters, digits, `.`, `_`, `-`, not starting with `.`: a folder
  /// name.
  std::string name;
  std::string description;  ///< `description:` of the main file or `--set`, empty when absent
  /// The sweep grid in row-major order (the first swept key varies slowest); empty without a sweep.
  /// Keys also given with `--set` are dropped from the sweep: the command line wins.
  std::vector<SweepVariant> sweep;
  std::map<std::string, CompareField> compare;  ///< `compare:` entries by sub-key
  std::vector<std::string> files;               ///< every file read, the main file first
  /// `eval.suite:` the test suite's named conditions, each a set of key overrides (checked like a
  /// sweep variant), in the file's order; empty when the file has none.
  std::vector<SweepVariant> suite;
};

/// An experiment file loaded into a root config struct.
template <class Root>
struct Experiment : ExperimentInfo {
  Root config;  ///< defaults where the files and overrides are silent
};

/// Aligned plain-text table (key, type, default, unit, allowed, doc) for `gaitlab --list-keys`.
std::string ListKeysText(const std::vector<KeyInfo>& keys);
/// Markdown tables, one per top-level section, for docs/experiment-files.md.
std::string ListKeysMarkdown(const std::vector<KeyInfo>& keys);

/// Levenshtein distance with adjacent transpositions (optimal string alignment).
int EditDistance(const std::string& a, const std::string& b);

/// Makes `text` safe as one path component: keeps letters, digits and `._=,+-`, drops brackets and
/// quotes, maps anything else to `_`.
std::string FilesystemSafe(const std::string& text);

namespace internal {

/// The value of one key, whatever its C++ type, as the erased core sees it.
using Value =
    std::variant<double, std::int64_t, std::uint64_t, bool, std::string, std::vector<double>,
                 std::vector<std::int64_t>, std::vector<std::string>>;

enum class ValueKind { kDouble, kInt, kUInt, kBool, kString, kDoubleList, kIntList, kStringList };

/// One key bound to a field through erased accessors on a `void*` root.
struct Binding {
  std::string key;
  ValueKind kind = ValueKind::kDouble;
  std::string unit;
  Range range;                       ///< numbers and number-list elements
  std::vector<std::string> choices;  ///< strings and string-list elements; empty = any
  std::string doc;
  std::size_t fixed_size = 0;  ///< list length of a std::array field, 0 = any length
  base::Count count;           ///< allowed list lengths of a std::vector field
  std::int64_t int_lo = std::numeric_limits<std::int64_t>::min();  ///< C++ type's limits (kInt)
  std::int64_t int_hi = std::numeric_limits<std::int64_t>::max();
  std::function<Value(const void* root)> get;
  std::function<void(void* root, const Value& value)> set;
};

/// A broken Validate() rule, named by the key of the field it is about.
struct RuleFailure {
  std::string key;       ///< the dotted key, without an element index
  std::string element;   ///< `[i]` when the rule is about one element of a list, else empty
  std::string value;     ///< the field's value as text
  std::string expected;  ///< what the rule expected, other fields named by their keys
};

/// What the core needs to know of the root type.
struct RootOps {
  std::function<std::shared_ptr<void>(const void* root)> clone;
  /// Runs every Validate() rule; the first broken one, if any.
  std::function<std::optional<RuleFailure>(const void* root)> check_rules;
};

/// The non-template schema: every parse, check, merge, emit and listing.
class SchemaCore {
 public:
  explicit SchemaCore(RootOps ops) : ops_(std::move(ops)) {}

  void AddBinding(Binding binding);
  /// `old_key` is no longer a key: a file that uses it is told to use `new_key`.
  void AddRename(std::string old_key, std::string new_key);
  bool HasKey(const std::string& key) const { return index_.count(key) != 0; }
  std::string Suggest(const std::string& key) const;

  /// An empty `path` loads the defaults and the overrides only.
  ExperimentInfo Load(void* root, const std::string& path,
                      const std::vector<std::string>& overrides) const;
  void Apply(void* root, const std::vector<Assignment>& assignments,
             const std::string& source) const;
  std::vector<KeyInfo> Keys(const void* defaults) const;
  std::string Emit(const void* root, const std::string& name, const std::string& description,
                   const std::vector<SweepVariant>& suite) const;

 private:
  struct Impl;
  bool IsSection(const std::string& prefix) const;

  RootOps ops_;
  std::vector<Binding> bindings_;
  std::map<std::string, std::size_t> index_;
  std::map<std::string, std::string> renamed_;
};

/// The core's kind of a field type; nullopt for a type the schema does not bind.
template <class T>
constexpr std::optional<ValueKind> KindOf() {
  using Element = typename base::ListTraits<T>::Element;
  if constexpr (std::is_same_v<T, double>) return ValueKind::kDouble;
  if constexpr (std::is_same_v<T, bool>) return ValueKind::kBool;
  if constexpr (std::is_same_v<T, std::string>) return ValueKind::kString;
  if constexpr (std::is_same_v<T, int> || std::is_same_v<T, std::int64_t>) return ValueKind::kInt;
  if constexpr (std::is_same_v<T, std::uint64_t>) return ValueKind::kUInt;
  if constexpr (base::ListTraits<T>::kIsList) {
    if constexpr (std::is_same_v<Element, double>) return ValueKind::kDoubleList;
    if constexpr (std::is_same_v<Element, int>) return ValueKind::kIntList;
    if constexpr (std::is_same_v<T, std::vector<std::string>>) return ValueKind::kStringList;
  }
  return std::nullopt;
}

template <class T>
concept SchemaField = KindOf<T>()
.has_value();

/// The field's value as the core's Value.
template <class T>
Value ToValue(const T& field) {
  using Element = typename base::ListTraits<T>::Element;
  if constexpr (std::is_same_v<T, int>) {
    return static_cast<std::int64_t>(field);
  } else if constexpr (base::ListTraits<T>::kIsList && std::is_same_v<Element, int>) {
    return std::vector<std::int64_t>(field.begin(), field.end());
  } else if constexpr (base::ListTraits<T>::kFixedSize > 0) {
    return std::vector<double>(field.begin(), field.end());
  } else {
    return field;
  }
}

/// Writes a Value the core has already checked against the binding (type, size, limits) to the
/// field.
template <class T>
void FromValue(const Value& value, T& field) {
  using Element = typename base::ListTraits<T>::Element;
  constexpr std::size_t kFixed = base::ListTraits<T>::kFixedSize;
  if constexpr (std::is_same_v<T, int>) {
    field = static_cast<int>(std::get<std::int64_t>(value));
  } else if constexpr (base::ListTraits<T>::kIsList && std::is_same_v<Element, int>) {
    const auto& v = std::get<std::vector<std::int64_t>>(value);
    if constexpr (kFixed > 0) {
      GAITLAB_DEMAND(v.size() == kFixed);
      for (std::size_t i = 0; i < kFixed; ++i) field[i] = static_cast<int>(v[i]);
    } else {
      field.assign(v.begin(), v.end());
    }
  } else if constexpr (kFixed > 0) {
    const auto& v = std::get<std::vector<double>>(value);
    GAITLAB_DEMAND(v.size() == kFixed);
    for (std::size_t i = 0; i < kFixed; ++i) field[i] = v[i];
  } else {
    field = std::get<T>(value);
  }
}

/// Calls `f(field)` on the index-th field (in Describe's order) of a root.
template <class F>
class FieldAt : public base::FieldVisitor<FieldAt<F>> {
 public:
  static constexpr bool kNoKeys = true;
  FieldAt(std::size_t index, F& f) : index_(index), f_(f) {}
  template <class T>
  void Visit(std::string_view, T& field, const base::FieldSpec&) {
    if (next_++ == index_) f_(field);
  }

 private:
  std::size_t index_;
  std::size_t next_ = 0;
  F& f_;
};

template <class Root, class F>
void WithField(Root& root, std::size_t index, F f) {
  FieldAt<F> at(index, f);
  root.Describe(at);
}

/// Reads the field WithField finds into `*out`. One type for every field, so that a root's
/// Describe is instantiated for it once, not once per field type.
struct ReadField {
  Value* out;
  template <class T>
  void operator()(const T& field) const {
    *out = ToValue(field);
  }
};

/// Writes `*value` to the field WithField finds (one type for every field, as ReadField).
struct WriteField {
  const Value* value;
  template <class T>
  void operator()(T& field) const {
    FromValue(*value, field);
  }
};

/// Binds every field a root's Describe declares.
template <class Root>
class Binder : public base::FieldVisitor<Binder<Root>> {
 public:
  explicit Binder(SchemaCore& core) : core_(core) {}

  template <class T>
  void Visit(std::string_view name, T& /*field*/, const base::FieldSpec& spec) {
    static_assert(SchemaField<T>, "unsupported field type for an experiment-file key");
    Binding b;
    b.key = this->Key(name);
    b.kind = *KindOf<T>();
    b.unit = std::string(spec.unit);
    b.range = spec.range;
    for (const std::string_view c : spec.choices) b.choices.emplace_back(c);
    b.doc = std::string(spec.doc);
    b.fixed_size = base::ListTraits<T>::kFixedSize;
    b.count = spec.count;
    using Element = typename base::ListTraits<T>::Element;
    if constexpr (std::is_same_v<Element, int>) {
      b.int_lo = std::numeric_limits<int>::min();
      b.int_hi = std::numeric_limits<int>::max();
    }
    Bind(b, next_++);
    core_.AddBinding(std::move(b));
  }
  void Renamed(std::string_view old_key, std::string_view new_key) {
    core_.AddRename(std::string(old_key), std::string(new_key));
  }

 private:
  // The erased accessors of the index-th field, apart from Visit so that they are one type per
  // root rather than one per field type (the compile time of a root with 200 keys).
  static void Bind(Binding& b, std::size_t index) {
    // The core only reads through `get`, so casting const away never writes a const object.
    b.get = [index](const void* root) {
      Value out;
      WithField(*const_cast<Root*>(static_cast<const Root*>(root)), index, ReadField{&out});
      return out;
    };
    b.set = [index](void* root, const Value& value) {
      WithField(*static_cast<Root*>(root), index, WriteField{&value});
    };
  }

  SchemaCore& core_;
  std::size_t next_ = 0;
};

/// The first broken Validate() rule of `root`, named by key.
template <class Root>
std::optional<RuleFailure> CheckRules(const Root& root) {
  try {
    base::CheckRules(root);
  } catch (const base::RuleBroken& e) {
    const base::KeyMap keys(root);
    std::string key = e.Key(keys);
    std::string element;
    if (const auto bracket = key.find('['); bracket != std::string::npos) {
      element = key.substr(bracket);
      key.erase(bracket);
    }
    return RuleFailure{key, element, e.value(), e.Expected(keys)};
  }
  return std::nullopt;
}

}  // namespace internal

/// The key schema of `Root` (default-constructible and copyable; its in-class defaults are the
/// keys' defaults), built from Root::Describe. Field types: those of base/fields.h.
template <class Root>
class Schema {
 public:
  Schema()
      : core_(internal::RootOps{[](const void* root) -> std::shared_ptr<void> {
                                  return std::make_shared<Root>(*static_cast<const Root*>(root));
                                },
                                [](const void* root) {
                                  return internal::CheckRules(*static_cast<const Root*>(root));
                                }}) {
    internal::Binder<Root> binder(core_);
    Root prototype;
    prototype.Describe(binder);
  }

  bool HasKey(const std::string& key) const { return core_.HasKey(key); }
  /// The closest known key to a misspelt one (or the new name of a renamed one), empty if none.
  std::string Suggest(const std::string& key) const { return core_.Suggest(key); }

  /// Reads `path`, resolves `extends`, applies `overrides` (`KEY=VALUE`, VALUE parsed as YAML),
  /// checks every key and value, runs every Validate() rule, and expands and checks the sweep grid.
  /// @throws ConfigError listing every mistake found (a missing or unparsable file alone).
  Experiment<Root> Load(const std::string& path,
                        const std::vector<std::string>& overrides = {}) const {
    Experiment<Root> experiment;
    static_cast<ExperimentInfo&>(experiment) = core_.Load(&experiment.config, path, overrides);
    return experiment;
  }

  /// The defaults with `overrides` applied, checked as Load checks a file (name `defaults`; a sweep
  /// can still come from `sweep.KEY=[...]` overrides).
  /// @throws ConfigError listing every mistake.
  Experiment<Root> LoadDefaults(const std::vector<std::string>& overrides = {}) const {
    Experiment<Root> experiment;
    static_cast<ExperimentInfo&>(experiment) = core_.Load(&experiment.config, "", overrides);
    return experiment;
  }

  /// Applies assignments (a sweep variant's, say) to `root` with the same checks as a file;
  /// `source` names them in errors. On error `root` is left unchanged.
  /// @throws ConfigError listing every mistake.
  void ApplyAssignments(Root& root, const std::vector<Assignment>& assignments,
                        const std::string& source = "sweep") const {
    core_.Apply(&root, assignments, source);
  }

  /// Every key with its type, default (read from `defaults`), unit, allowed values and doc.
  std::vector<KeyInfo> Keys(const Root& defaults = Root{}) const { return core_.Keys(&defaults); }

  /// The resolved config as a YAML document (every key, nested by section, numbers in shortest
  /// round-trip form, then the test suite); loading it gives back `root`, `name`, `description`
  /// and `suite`.
  std::string Emit(const Root& root, const std::string& name = "",
                   const std::string& description = "",
                   const std::vector<SweepVariant>& suite = {}) const {
    return core_.Emit(&root, name, description, suite);
  }

 private:
  internal::SchemaCore core_;
};

}  // namespace app::schema
