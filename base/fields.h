#pragma once
/// Config structs declare each field once, beside the struct (docs/design.md §7): its key name,
/// unit, allowed range and a doc line, in a `Describe` member that any visitor can walk, the way
/// Drake's `Serialize(Archive*)` visits its config structs. The field's default is its in-class
/// initialiser. From that one list come the experiment file's keys, `--list-keys`,
/// docs/experiment-files.md, range checks, checkpoint layouts and the key an error names.
///
///     struct LoadConfig {
///       double mass_kg = 0.0;
///       std::string mode = "fused";
///
///       template <class V>
///       void Describe(V& v) {
///         v.Field("mass_kg", mass_kg, "kg", base::Range::Closed(0, 50), "payload mass");
///         v.Choice("mode", mode, {"fused", "force"}, "how the payload acts on the limb");
///       }
///       /// Rules that tie several fields together, if any (base::Require); ranges are Describe's.
///       void Validate() const;
///     };
///
/// What a Describe may call on its visitor:
///   Field(name, field, unit, range, doc [, Count])  a number or a list of numbers
///   Flag(name, field, doc)                          a bool
///   Text(name, field, doc)                          any string
///   Choice(name, field, {choices}, doc [, Count])   a string, or a list of strings, from a set
///                                                   (or from a span over a longer-lived table)
///   Section(name, sub)                              sub's fields under `name.`
///   Inline(sub)                                     sub's fields at this level
///   Renamed(old_key, new_key)                       a key that moved (the loader says so)
///   Retired(old_key, instead)                       a key that no longer acts: a file that has it
///                                                   still loads, with a warning saying `instead`
/// A `name` may be dotted (`task.reach_threshold_m`) to file a field under another section.
/// Field types: double, int, std::int64_t, std::uint64_t, bool, std::string, and std::vector or
/// std::array of double or int, std::vector<std::string>. Units are SI (`1` for a dimensionless
/// number, `deg` where a key ends in `_deg`).
///
/// Describe is a template on a non-const struct so that one list serves readers and writers;
/// read-only visitors (Check, KeyMap) visit a const struct through const_cast and never write.

#include <algorithm>
#include <array>
#include <cstddef>
#include <cstdint>
#include <initializer_list>
#include <limits>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <vector>

#include "base/format.h"
#include "base/range.h"

namespace base {

/// How many elements a list field may hold.
struct Count {
  std::size_t min = 0;
  std::size_t max = std::numeric_limits<std::size_t>::max();
};

/// Everything a Describe line says of a field besides its name.
struct FieldSpec {
  std::string_view unit;  ///< SI unit, `1` for dimensionless, empty for flags and names
  Range range;            ///< numbers and each element of a number list
  std::string_view doc;
  Count count;                                ///< list fields
  std::span<const std::string_view> choices;  ///< strings: the allowed values; empty = any
};

/// Whether T is a std::vector or std::array, and of what.
template <class T>
struct ListTraits {
  static constexpr bool kIsList = false;
  static constexpr std::size_t kFixedSize = 0;
  using Element = T;
};
template <class T>
struct ListTraits<std::vector<T>> {
  static constexpr bool kIsList = true;
  static constexpr std::size_t kFixedSize = 0;
  using Element = T;
};
template <class T, std::size_t N>
struct ListTraits<std::array<T, N>> {
  static constexpr bool kIsList = true;
  static constexpr std::size_t kFixedSize = N;
  using Element = T;
};

template <class T>
concept Number = std::is_same_v<T, double> || std::is_same_v<T, int> ||
    std::is_same_v<T, std::int64_t> || std::is_same_v<T, std::uint64_t>;
template <class T>
concept NumberOrList = Number<T> ||
    (ListTraits<T>::kIsList && (std::is_same_v<typename ListTraits<T>::Element, double> ||
                                std::is_same_v<typename ListTraits<T>::Element, int>));
template <class T>
concept StringOrList =
    std::is_same_v<T, std::string> || std::is_same_v<T, std::vector<std::string>>;

/// The base of every visitor: turns the Describe vocabulary into one call per field,
/// `derived.Visit(name, field, spec)`, and walks sections; `Key(name)` is the field's dotted key
/// (built only by visitors that need it; one that never does declares `static constexpr bool
/// kNoKeys = true`). A visitor may hide `Enter(sub)` (called for sections and inlined structs) and
/// `Renamed` and `Retired`.
template <class Derived>
class FieldVisitor {
 public:
  template <NumberOrList T>
  void Field(std::string_view name, T& field, std::string_view unit, Range range,
             std::string_view doc, Count count = {}) {
    self().Visit(name, field, FieldSpec{unit, range, doc, count, {}});
  }
  void Flag(std::string_view name, bool& field, std::string_view doc) {
    self().Visit(name, field, FieldSpec{{}, {}, doc, {}, {}});
  }
  void Text(std::string_view name, std::string& field, std::string_view doc) {
    self().Visit(name, field, FieldSpec{{}, {}, doc, {}, {}});
  }
  template <StringOrList T>
  void Choice(std::string_view name, T& field, std::initializer_list<std::string_view> choices,
              std::string_view doc, Count count = {}) {
    self().Visit(name, field,
                 FieldSpec{{}, {}, doc, count, std::span(choices.begin(), choices.size())});
  }
  /// The choices from a table that outlives the visit (an engine registry's names, say).
  template <StringOrList T>
  void Choice(std::string_view name, T& field, std::span<const std::string_view> choices,
              std::string_view doc, Count count = {}) {
    self().Visit(name, field, FieldSpec{{}, {}, doc, count, choices});
  }
  template <class S>
  void Section(std::string_view name, S& sub) {
    if constexpr (requires { Derived::kNoKeys; }) {
      self().Enter(sub);  // a visitor that never asks for keys skips building them
    } else {
      std::string outer = std::exchange(prefix_, Key(name));
      self().Enter(sub);
      prefix_ = std::move(outer);
    }
  }
  template <class S>
  void Inline(S& sub) {
    self().Enter(sub);
  }
  void Renamed(std::string_view /*old_key*/, std::string_view /*new_key*/) {}
  void Retired(std::string_view /*old_key*/, std::string_view /*instead*/) {}

  /// Visits `sub`'s fields; a visitor hides it to act before or after.
  template <class S>
  void Enter(S& sub) {
    sub.Describe(self());
  }

 protected:
  std::string Key(std::string_view name) const {
    return prefix_.empty() ? std::string(name) : prefix_ + "." + std::string(name);
  }

 private:
  Derived& self() { return static_cast<Derived&>(*this); }
  std::string prefix_;
};

/// Visits a const struct with a read-only visitor.
template <class S, class V>
void DescribeConst(const S& config, V& visitor) {
  const_cast<S&>(config).Describe(visitor);
}

/// Field addresses and their keys, so that an error about a field can name its key.
class KeyMap : public FieldVisitor<KeyMap> {
 public:
  KeyMap() = default;
  /// The keys of `config`'s fields, relative to it.
  template <class S>
  explicit KeyMap(const S& config) {
    Add("", config);
  }
  /// Adds `config`'s fields under `section` (empty: at the top).
  template <class S>
  KeyMap& Add(std::string_view section, const S& config) {
    if (section.empty()) {
      Inline(const_cast<S&>(config));
    } else {
      Section(section, const_cast<S&>(config));
    }
    return *this;
  }

  template <class T>
  void Visit(std::string_view name, T& field, const FieldSpec&) {
    const std::string key = Key(name);
    entries_.push_back({key, &field, sizeof(T), 0});
    if constexpr (ListTraits<T>::kIsList) {
      using E = typename ListTraits<T>::Element;
      if (!field.empty()) entries_.push_back({key, field.data(), sizeof(E), field.size()});
    }
  }

  /// The key of the field (or list element, as `key[i]`) of `size` bytes at `address`; empty if it
  /// is not a described field.
  std::string KeyOf(const void* address, std::size_t size) const {
    const auto* at = static_cast<const char*>(address);
    for (const Entry& e : entries_) {
      const auto* begin = static_cast<const char*>(e.address);
      if (e.elements == 0 && at == begin && size == e.size) return e.key;
      if (e.elements > 0 && size == e.size && at >= begin && at < begin + e.size * e.elements &&
          (at - begin) % e.size == 0) {
        return e.key + "[" + std::to_string((at - begin) / e.size) + "]";
      }
    }
    return "";
  }

 private:
  struct Entry {
    std::string key;
    const void* address;
    std::size_t size;      // of the field, or of one element
    std::size_t elements;  // 0: the whole field; else a list's elements
  };
  std::vector<Entry> entries_;
};

/// A field (a key) with a bad value; what() is `KEY = VALUE is out of range: expected ...`.
class InvalidField : public std::invalid_argument {
 public:
  InvalidField(std::string key, std::string value, std::string expected)
      : std::invalid_argument(key + " = " + value + " is out of range: expected " + expected),
        key_(std::move(key)),
        value_(std::move(value)),
        expected_(std::move(expected)) {}
  const std::string& key() const { return key_; }
  const std::string& value() const { return value_; }
  const std::string& expected() const { return expected_; }

 private:
  std::string key_, value_, expected_;
};

/// A rule of a Validate() is broken: thrown by Require with the field's address, which Check (or
/// the experiment loader) turns into the field's key.
class RuleBroken : public std::invalid_argument {
 public:
  struct FieldRef {
    const void* address;
    std::size_t size;
  };
  RuleBroken(FieldRef field, std::string value, std::string expected, std::vector<FieldRef> refs)
      : std::invalid_argument("a config rule is broken: expected " + expected),
        field_(field),
        value_(std::move(value)),
        expected_(std::move(expected)),
        refs_(std::move(refs)) {}

  /// The field's key in `keys`.
  std::string Key(const KeyMap& keys) const { return keys.KeyOf(field_.address, field_.size); }
  const std::string& value() const { return value_; }
  /// What was expected, each `{}` replaced by the key of the next field passed to Require.
  std::string Expected(const KeyMap& keys) const {
    std::string out;
    std::size_t next = 0;
    for (std::size_t i = 0; i < expected_.size(); ++i) {
      if (expected_.compare(i, 2, "{}") == 0 && next < refs_.size()) {
        out += keys.KeyOf(refs_[next].address, refs_[next].size);
        ++next;
        ++i;
      } else {
        out += expected_[i];
      }
    }
    return out;
  }
  InvalidField Resolve(const KeyMap& keys) const {
    return InvalidField(Key(keys), value_, Expected(keys));
  }

 private:
  FieldRef field_;
  std::string value_;
  std::string expected_;
  std::vector<FieldRef> refs_;
};

/// A rule tying fields together, for Validate(): unless `ok`, throws RuleBroken naming `field`,
/// with `expected` saying what was expected; each `{}` in it becomes the key of the next of
/// `others`: `Require(lower < upper, lower, "below {}", upper)`.
template <class T, class... Others>
void Require(bool ok, const T& field, std::string_view expected, const Others&... others) {
  if (ok) return;
  throw RuleBroken({&field, sizeof(T)}, FormatValue(field), std::string(expected),
                   {RuleBroken::FieldRef{&others, sizeof(Others)}...});
}

/// What a field's spec allows, for messages: `(0, 1] kg`, `one of fused | force`.
inline std::string Allowed(const FieldSpec& spec) {
  if (!spec.choices.empty()) {
    std::string out = "one of ";
    for (std::size_t i = 0; i < spec.choices.size(); ++i) {
      out += (i ? " | " : "") + std::string(spec.choices[i]);
    }
    return out;
  }
  std::string out = spec.range.ToString();
  if (!spec.unit.empty() && spec.unit != "1") out += " " + std::string(spec.unit);
  return out;
}

/// Checks every field against its spec (the range of each number, the choices of each string, the
/// length of each list); throws InvalidField naming the first one outside.
class SpecChecker : public FieldVisitor<SpecChecker> {
 public:
  template <class T>
  void Visit(std::string_view name, const T& field, const FieldSpec& spec) {
    const std::string key = Key(name);
    if constexpr (ListTraits<T>::kIsList) {
      if (field.size() < spec.count.min || field.size() > spec.count.max) {
        throw InvalidField(key, FormatValue(field), CountText(spec.count));
      }
      for (std::size_t i = 0; i < field.size(); ++i) {
        if (!Allows(spec, field[i])) {
          throw InvalidField(key + "[" + std::to_string(i) + "]", FormatValue(field[i]),
                             Allowed(spec));
        }
      }
    } else if (!Allows(spec, field)) {
      throw InvalidField(key, FormatValue(field), Allowed(spec));
    }
  }

  static std::string CountText(const Count& c) {
    if (c.max == std::numeric_limits<std::size_t>::max()) {
      return "at least " + std::to_string(c.min) + " elements";
    }
    return std::to_string(c.min) + " to " + std::to_string(c.max) + " elements";
  }

 private:
  template <class E>
  static bool Allows(const FieldSpec& spec, const E& value) {
    if constexpr (std::is_same_v<E, bool>) {
      return true;
    } else if constexpr (std::is_arithmetic_v<E>) {
      return spec.range.Contains(static_cast<double>(value));
    } else {
      return spec.choices.empty() ||
             std::find(spec.choices.begin(), spec.choices.end(), value) != spec.choices.end();
    }
  }
};

/// Runs every Validate() of a struct and of its sections, the sections' first.
class RuleChecker : public FieldVisitor<RuleChecker> {
 public:
  static constexpr bool kNoKeys = true;
  template <class T>
  void Visit(std::string_view, const T&, const FieldSpec&) {}

  template <class S>
  void Enter(S& sub) {
    sub.Describe(*this);
    if constexpr (requires(const S& s) { s.Validate(); }) std::as_const(sub).Validate();
  }
};

/// Runs `config`'s Validate() rules and its sections' (not the field specs: a loader checks those
/// as it parses). @throws RuleBroken for the first broken rule.
template <class S>
void CheckRules(const S& config) {
  RuleChecker checker;
  checker.Inline(const_cast<S&>(config));
}

/// Runs `rules` (a callable whose checks are base::Require calls) and turns a broken rule into an
/// InvalidField named by `keys`: how a module checks rules that span the configs it is given.
template <class F>
void CheckRule(F&& rules, const KeyMap& keys) {
  try {
    rules();
  } catch (const RuleBroken& e) {
    throw e.Resolve(keys);
  }
}

/// Checks `config` whole: every field against its Describe spec, then every Validate() rule.
/// Modules call it on the configs they are built from, with the section name the experiment file
/// gives the struct (`dqn`, `limb`, ...), so that their messages name the keys a user writes.
/// @throws InvalidField naming the key (under `section`) and what it allows.
template <class S>
void Check(const S& config, std::string_view section = {}) {
  SpecChecker specs;
  if (section.empty()) {
    specs.Inline(const_cast<S&>(config));
  } else {
    specs.Section(section, const_cast<S&>(config));
  }
  CheckRule([&] { CheckRules(config); }, KeyMap().Add(section, config));
}

}  // namespace base
