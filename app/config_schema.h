#pragma once
/// Experiment files (DESIGN §5): a typed key schema over a root config struct, read from YAML.
///
/// The integrator binds every key of the experiment file to a field of the root struct once:
///
///     app::Schema<Root> schema;
///     schema.Add("dqn.lr", &Root::dqn, &DqnConfig::lr, "1", app::Range::LeftOpen(0, 1),
///                "Adam step size");
///     schema.AddChoice("load.mode", &Root::load, &LoadConfig::mode, {"fused", "force"},
///                      "how the payload acts on the limb");
///     schema.SetValidator([](const Root& r) { r.limb.Validate(); });
///     auto loaded = schema.Load("experiments/quickstart.yaml", {"dqn.lr=3e-4"});
///
/// An experiment file is a YAML mapping; nested mappings flatten to dotted keys (`dqn: {lr: 3e-4}`
/// is `dqn.lr`, and so is a top-level `dqn.lr: 3e-4`). Reserved top-level keys: `extends` (a path
/// or a list of paths relative to the file, merged depth-first, the extending file winning),
/// `name`, `description`, `sweep` (dotted key → list of values; the Cartesian product is a grid of
/// variants) and `compare` (a mapping of strings or lists of strings, returned as plain data).
/// Every mistake in a file is collected and reported together in one ConfigError, one line per
/// mistake: `FILE:LINE: key 'K': expected ..., got ...`.
///
/// The logic lives in config_schema.cpp behind a type-erased core; this header only turns typed
/// member pointers or accessors into erased get/set functions. yaml-cpp stays out of it.

#include <array>
#include <cassert>
#include <cstdint>
#include <functional>
#include <limits>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <utility>
#include <variant>
#include <vector>

namespace app {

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

/// The allowed interval of a numeric key (each element of a list key). Unbounded sides use ±inf; an
/// infinite value is accepted only where a closed bound is itself infinite, NaN only with
/// `allow_nan`.
struct Range {
  double lo = -std::numeric_limits<double>::infinity();
  double hi = std::numeric_limits<double>::infinity();
  bool lo_open = true;
  bool hi_open = true;
  bool allow_nan = false;

  /// Every finite number.
  static Range Any() { return {}; }
  /// [lo, hi]
  static Range Closed(double lo, double hi) { return {lo, hi, false, false}; }
  /// (lo, hi)
  static Range Open(double lo, double hi) { return {lo, hi, true, true}; }
  /// (lo, hi]
  static Range LeftOpen(double lo, double hi) { return {lo, hi, true, false}; }
  /// [lo, hi)
  static Range RightOpen(double lo, double hi) { return {lo, hi, false, true}; }
  /// [lo, inf)
  static Range AtLeast(double lo) {
    return {lo, std::numeric_limits<double>::infinity(), false, true};
  }
  /// (lo, inf)
  static Range Above(double lo) {
    return {lo, std::numeric_limits<double>::infinity(), true, true};
  }

  bool Contains(double x) const;
  /// True when no bound restricts a finite value.
  bool unbounded() const;
  /// Interval notation with shortest round-trip numbers: `(0, 1]`, `[0, inf)`.
  std::string ToString() const;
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
  std::int64_t int_lo = std::numeric_limits<std::int64_t>::min();  ///< C++ type's limits (kInt)
  std::int64_t int_hi = std::numeric_limits<std::int64_t>::max();
  std::function<Value(const void* root)> get;
  std::function<void(void* root, const Value& value)> set;
};

/// What the core needs to know of the root type.
struct RootOps {
  std::function<std::shared_ptr<void>(const void* root)> clone;
  std::function<void(const void* root)> validate;  ///< may be empty
};

/// The non-template schema: every parse, check, merge, emit and listing.
class SchemaCore {
 public:
  explicit SchemaCore(RootOps ops) : ops_(std::move(ops)) {}

  void AddBinding(Binding binding);
  void SetValidator(std::function<void(const void*)> validate) {
    ops_.validate = std::move(validate);
  }
  bool HasKey(const std::string& key) const { return index_.count(key) != 0; }
  std::string Suggest(const std::string& key) const;

  /// An empty `path` loads the defaults and the overrides only.
  ExperimentInfo Load(void* root, const std::string& path,
                      const std::vector<std::string>& overrides) const;
  void Apply(void* root, const std::vector<Assignment>& assignments,
             const std::string& source) const;
  std::vector<KeyInfo> Keys(const void* defaults) const;
  std::string Emit(const void* root, const std::string& name, const std::string& description) const;

 private:
  struct Impl;
  bool IsSection(const std::string& prefix) const;

  RootOps ops_;
  std::vector<Binding> bindings_;
  std::map<std::string, std::size_t> index_;
};

template <class T>
struct KindOf;
template <>
struct KindOf<double> {
  static constexpr ValueKind kKind = ValueKind::kDouble;
};
template <>
struct KindOf<bool> {
  static constexpr ValueKind kKind = ValueKind::kBool;
};
template <>
struct KindOf<std::string> {
  static constexpr ValueKind kKind = ValueKind::kString;
};
template <>
struct KindOf<int> {
  static constexpr ValueKind kKind = ValueKind::kInt;
};
template <>
struct KindOf<std::int64_t> {
  static constexpr ValueKind kKind = ValueKind::kInt;
};
template <>
struct KindOf<std::uint64_t> {
  static constexpr ValueKind kKind = ValueKind::kUInt;
};
template <>
struct KindOf<std::vector<double>> {
  static constexpr ValueKind kKind = ValueKind::kDoubleList;
};
template <>
struct KindOf<std::vector<int>> {
  static constexpr ValueKind kKind = ValueKind::kIntList;
};
template <>
struct KindOf<std::vector<std::string>> {
  static constexpr ValueKind kKind = ValueKind::kStringList;
};
template <std::size_t N>
struct KindOf<std::array<double, N>> {
  static constexpr ValueKind kKind = ValueKind::kDoubleList;
};

template <class T>
concept SchemaField = requires {
  KindOf<T>::kKind;
};

template <class T>
struct ArraySize {
  static constexpr std::size_t kSize = 0;
};
template <std::size_t N>
struct ArraySize<std::array<double, N>> {
  static constexpr std::size_t kSize = N;
};

/// The field's value as the core's Value.
template <class T>
Value ToValue(const T& field) {
  if constexpr (std::is_same_v<T, int>) {
    return static_cast<std::int64_t>(field);
  } else if constexpr (std::is_same_v<T, std::vector<int>>) {
    return std::vector<std::int64_t>(field.begin(), field.end());
  } else if constexpr (ArraySize<T>::kSize > 0) {
    return std::vector<double>(field.begin(), field.end());
  } else {
    return field;
  }
}

/// Writes a Value the core has already checked against the binding (type, size, limits) to the
/// field.
template <class T>
void FromValue(const Value& value, T& field) {
  if constexpr (std::is_same_v<T, int>) {
    field = static_cast<int>(std::get<std::int64_t>(value));
  } else if constexpr (std::is_same_v<T, std::vector<int>>) {
    const auto& v = std::get<std::vector<std::int64_t>>(value);
    field.assign(v.begin(), v.end());
  } else if constexpr (ArraySize<T>::kSize > 0) {
    const auto& v = std::get<std::vector<double>>(value);
    assert(v.size() == field.size());
    for (std::size_t i = 0; i < field.size(); ++i) field[i] = v[i];
  } else {
    field = std::get<T>(value);
  }
}

}  // namespace internal

/// A typed key schema over `Root` (default-constructible and copyable; its in-class defaults are
/// the keys' defaults). Supported field types: double, int, std::int64_t, std::uint64_t, bool,
/// std::string, std::vector<double>, std::vector<int>, std::array<double, N>,
/// std::vector<std::string>.
template <class Root>
class Schema {
 public:
  Schema()
      : core_(internal::RootOps{[](const void* root) -> std::shared_ptr<void> {
                                  return std::make_shared<Root>(*static_cast<const Root*>(root));
                                },
                                {}}) {}

  /// Binds `key` to the field `accessor(root)` returns (a `T&`). `unit` is the SI unit (`1` for a
  /// dimensionless number, empty for flags and names); `range` bounds numbers and number-list
  /// elements (ignored for other types).
  template <class Accessor>
  requires std::is_invocable_v<Accessor, Root&>
  void Add(std::string key, Accessor accessor, std::string unit, Range range, std::string doc) {
    AddField(std::move(key), std::move(accessor), std::move(unit), range, {}, std::move(doc));
  }
  /// Binds `key` to `root.*member`.
  template <internal::SchemaField T>
  void Add(std::string key, T Root::*member, std::string unit, Range range, std::string doc) {
    Add(
        std::move(key), [member](Root& r) -> T& { return r.*member; }, std::move(unit), range,
        std::move(doc));
  }
  /// Binds `key` to `(root.*section).*member`, e.g. `Add("dqn.lr", &Root::dqn, &DqnConfig::lr,
  /// ...)`.
  template <class S, internal::SchemaField T>
  void Add(std::string key, S Root::*section, T S::*member, std::string unit, Range range,
           std::string doc) {
    Add(
        std::move(key), [section, member](Root& r) -> T& { return (r.*section).*member; },
        std::move(unit), range, std::move(doc));
  }

  /// Binds a string (or a list of strings) key whose values must be one of `choices`.
  template <class Accessor>
  requires std::is_invocable_v<Accessor, Root&>
  void AddChoice(std::string key, Accessor accessor, std::vector<std::string> choices,
                 std::string doc) {
    using T = std::remove_cvref_t<std::invoke_result_t<Accessor, Root&>>;
    static_assert(std::is_same_v<T, std::string> || std::is_same_v<T, std::vector<std::string>>,
                  "AddChoice binds std::string or std::vector<std::string> fields");
    assert(!choices.empty());
    AddField(std::move(key), std::move(accessor), "", Range{}, std::move(choices), std::move(doc));
  }
  template <class T>
  void AddChoice(std::string key, T Root::*member, std::vector<std::string> choices,
                 std::string doc) {
    AddChoice(
        std::move(key), [member](Root& r) -> T& { return r.*member; }, std::move(choices),
        std::move(doc));
  }
  template <class S, class T>
  void AddChoice(std::string key, S Root::*section, T S::*member, std::vector<std::string> choices,
                 std::string doc) {
    AddChoice(
        std::move(key), [section, member](Root& r) -> T& { return (r.*section).*member; },
        std::move(choices), std::move(doc));
  }

  /// A whole-config check run after every load and apply (cross-field rules, the structs'
  /// Validate()). A std::invalid_argument it throws becomes a ConfigError; the first known key its
  /// message names decides the key and the line reported.
  void SetValidator(std::function<void(const Root&)> validate) {
    core_.SetValidator([validate = std::move(validate)](const void* root) {
      validate(*static_cast<const Root*>(root));
    });
  }

  bool HasKey(const std::string& key) const { return core_.HasKey(key); }
  /// The closest known key to a misspelt one, empty if none is close.
  std::string Suggest(const std::string& key) const { return core_.Suggest(key); }

  /// Reads `path`, resolves `extends`, applies `overrides` (`KEY=VALUE`, VALUE parsed as YAML),
  /// checks every key and value, expands and checks the sweep grid, and runs the validator.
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
  /// round-trip form); loading it gives back `root`, `name` and `description`.
  std::string Emit(const Root& root, const std::string& name = "",
                   const std::string& description = "") const {
    return core_.Emit(&root, name, description);
  }

 private:
  template <class Accessor>
  void AddField(std::string key, Accessor accessor, std::string unit, Range range,
                std::vector<std::string> choices, std::string doc) {
    using T = std::remove_cvref_t<std::invoke_result_t<Accessor, Root&>>;
    static_assert(std::is_lvalue_reference_v<std::invoke_result_t<Accessor, Root&>>,
                  "the accessor must return a reference to the field");
    static_assert(internal::SchemaField<T>, "unsupported field type for an experiment-file key");
    internal::Binding b;
    b.key = std::move(key);
    b.kind = internal::KindOf<T>::kKind;
    b.unit = std::move(unit);
    b.range = range;
    b.choices = std::move(choices);
    b.doc = std::move(doc);
    b.fixed_size = internal::ArraySize<T>::kSize;
    if constexpr (std::is_same_v<T, int> || std::is_same_v<T, std::vector<int>>) {
      b.int_lo = std::numeric_limits<int>::min();
      b.int_hi = std::numeric_limits<int>::max();
    }
    // The core only reads through `get`, so casting const away never writes a const object.
    b.get = [accessor](const void* root) {
      return internal::ToValue<T>(
          std::invoke(accessor, *const_cast<Root*>(static_cast<const Root*>(root))));
    };
    b.set = [accessor](void* root, const internal::Value& value) {
      internal::FromValue<T>(value, std::invoke(accessor, *static_cast<Root*>(root)));
    };
    core_.AddBinding(std::move(b));
  }

  internal::SchemaCore core_;
};

}  // namespace app
