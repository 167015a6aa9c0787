#include "app/lab/tune_space.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <map>
#include <set>

#include <yaml-cpp/yaml.h>

namespace app::lab {
namespace {

using schema::ConfigError;
using schema::ConfigIssue;

constexpr const char* kParams = "params";
constexpr const char* kDescription = "description";
constexpr std::array<const char*, 4> kDistributions{"uniform", "log_uniform", "int", "categorical"};
/// The project's report seeds (docs/RESULTS.md): no study may tune on one, whatever its space's
/// report_seeds say.
constexpr int kFirstReportSeed = 101;
constexpr int kLastReportSeed = 110;
/// The weight objective torque_balance compares with 0 (the seed without the term).
constexpr const char* kTorqueWeight = "reward.torque_balance";

int LineOf(const YAML::Node& node) {
  return node.Mark().line + 1;
}

// `word`'s nearest of `names` within two edits, as " did you mean 'X'?", or "".
template <class Names>
std::string DidYouMean(const std::string& word, const Names& names) {
  std::string best;
  int best_distance = 3;
  for (const auto& name : names) {
    const int d = schema::EditDistance(word, name);
    if (d < best_distance) {
      best_distance = d;
      best = name;
    }
  }
  return best.empty() ? "" : ", did you mean '" + best + "'?";
}

// A scalar or a flow-style collection as the one-line YAML text an assignment takes.
std::string YamlText(const YAML::Node& node) {
  YAML::Emitter out;
  out << YAML::Flow << node;
  return out.c_str();
}

class SpaceReader {
 public:
  SpaceReader(std::string file, const ExperimentConfig& base)
      : file_(std::move(file)), base_(base) {
    for (const schema::KeyInfo& k : ExperimentSchema().Keys(base)) types_[k.key] = k.type;
  }

  TuneSpace Read() {
    TuneSpace space;
    space.file = file_;
    YAML::Node root;
    try {
      if (!std::filesystem::is_regular_file(file_)) {
        throw ConfigError(file_, 0, "", "no such file (a search space, YAML: docs/tuning.md)");
      }
      if (std::filesystem::file_size(file_) > schema::kMaxExperimentFileBytes) {
        throw ConfigError(file_, 0, "", "larger than 1 MiB: not a search space");
      }
      root = YAML::LoadFile(file_);
    } catch (const YAML::Exception& e) {
      throw ConfigError(file_, e.mark.line + 1, "", "not valid YAML: " + e.msg);
    }
    if (!root.IsMap()) {
      throw ConfigError(file_, LineOf(root), "",
                        "expected a mapping of settings and `params:` (docs/tuning.md)");
    }
    bool have_params = false;
    for (const auto& entry : root) {
      const std::string key = entry.first.as<std::string>("");
      const int line = LineOf(entry.first);
      if (key == kParams) {
        have_params = true;
        ReadParams(entry.second, &space);
      } else if (key == kDescription) {
        space.description = entry.second.as<std::string>("");
      } else {
        ReadSetting(key, entry.second, line, &space.settings);
      }
    }
    if (!have_params) Issue(1, kParams, "missing: the space names at least one key to choose");
    CheckSeeds(space.settings, root);
    CheckObjective(space, root);
    if (!issues_.empty()) throw ConfigError(issues_);
    return space;
  }

 private:
  void Issue(int line, std::string key, std::string message) {
    issues_.push_back({file_, line, std::move(key), std::move(message)});
  }

  void ReadSetting(const std::string& key, const YAML::Node& value, int line,
                   TuneSettings* settings) {
    const auto& settings_schema = TuneSettingsSchema();
    if (!settings_schema.HasKey(key)) {
      std::vector<std::string> names{kParams, kDescription};
      for (const schema::KeyInfo& k : settings_schema.Keys()) names.push_back(k.key);
      Issue(line, key, "unknown setting" + DidYouMean(key, names));
      return;
    }
    try {
      settings_schema.ApplyAssignments(*settings, {{key, YamlText(value)}}, file_);
    } catch (const ConfigError& e) {
      for (const ConfigIssue& i : e.issues) Issue(line, key, i.message);
    }
  }

  void ReadParams(const YAML::Node& params, TuneSpace* space) {
    if (!params.IsMap() || params.size() == 0) {
      Issue(LineOf(params), kParams,
            "expected a mapping of experiment keys to distributions, e.g. `dqn.lr: "
            "{log_uniform: [1.0e-4, 1.0e-2]}`");
      return;
    }
    std::set<std::string> seen;
    for (const auto& entry : params) {
      TuneParam p;
      p.key = entry.first.as<std::string>("");
      p.line = LineOf(entry.first);
      if (!seen.insert(p.key).second) {
        Issue(p.line, p.key, "given twice");
        continue;
      }
      if (ReadParam(entry.second, &p)) space->params.push_back(std::move(p));
    }
  }

  // One parameter; false (with its issues) when it is wrong.
  bool ReadParam(const YAML::Node& spec, TuneParam* p) {
    const auto type = types_.find(p->key);
    if (type == types_.end()) {
      const std::string near = ExperimentSchema().Suggest(p->key);
      Issue(p->line, p->key,
            "unknown experiment key" + (near.empty() ? "" : ", did you mean '" + near + "'?"));
      return false;
    }
    if (p->key == "seed") {
      Issue(p->line, p->key, "the seed is not tuned: the space's `seeds` are the tuning seeds");
      return false;
    }
    if (!spec.IsMap() || spec.size() != 1) {
      Issue(p->line, p->key,
            "expected one distribution, e.g. {uniform: [LOW, HIGH]} (uniform, log_uniform, int "
            "or categorical)");
      return false;
    }
    const auto dist = *spec.begin();
    p->distribution = dist.first.as<std::string>("");
    const YAML::Node& args = dist.second;
    const auto known = std::find(kDistributions.begin(), kDistributions.end(), p->distribution);
    if (known == kDistributions.end()) {
      Issue(p->line, p->key,
            "unknown distribution '" + p->distribution + "'" +
                DidYouMean(p->distribution, kDistributions) +
                " (uniform, log_uniform, int or categorical)");
      return false;
    }
    const std::string& t = type->second;
    if (p->distribution == "categorical") return ReadChoices(args, t, p);

    const bool integer_key = t == "integer" || t == "unsigned integer";
    if (p->distribution == "int" ? !integer_key : t != "number") {
      Issue(p->line, p->key,
            p->distribution + " draws " + (p->distribution == "int" ? "integers" : "numbers") +
                ", and this key is " + t + (integer_key ? ": use int" : "") +
                (t == "bool" || t == "string" ? ": use categorical" : ""));
      return false;
    }
    if (!args.IsSequence() || args.size() != 2) {
      Issue(p->line, p->key, p->distribution + " takes [LOW, HIGH]");
      return false;
    }
    bool ok = true;
    const auto bound = [&](const YAML::Node& n, double* out) {
      try {
        *out = n.as<double>();
        if (!std::isfinite(*out)) throw YAML::Exception(n.Mark(), "not finite");
        if (p->distribution == "int" && *out != std::floor(*out))
          throw YAML::Exception(n.Mark(), "not an integer");
      } catch (const YAML::Exception&) {
        Issue(p->line, p->key,
              p->distribution + ": bound '" + n.as<std::string>("?") + "' is not " +
                  (p->distribution == "int" ? "an integer" : "a finite number"));
        ok = false;
      }
    };
    bound(args[0], &p->low);
    bound(args[1], &p->high);
    if (!ok) return false;
    if (!(p->low < p->high)) {
      Issue(p->line, p->key,
            p->distribution + ": LOW must be below HIGH, got [" + YamlText(args[0]) + ", " +
                YamlText(args[1]) + "]");
      return false;
    }
    if (p->distribution == "log_uniform" && p->low <= 0) {
      Issue(p->line, p->key, "log_uniform: LOW must be above 0, got " + YamlText(args[0]));
      return false;
    }
    return FitsKey(p->line, p->key, "LOW " + YamlText(args[0]), YamlText(args[0])) &
           FitsKey(p->line, p->key, "HIGH " + YamlText(args[1]), YamlText(args[1]));
  }

  bool ReadChoices(const YAML::Node& args, const std::string& type, TuneParam* p) {
    if (type.find("list") != std::string::npos) {
      Issue(p->line, p->key, "categorical draws one value, and this key is a " + type);
      return false;
    }
    if (!args.IsSequence() || args.size() < 2) {
      Issue(p->line, p->key, "categorical takes a list of at least two values");
      return false;
    }
    bool ok = true;
    for (const YAML::Node& c : args) {
      if (!c.IsScalar()) {
        Issue(p->line, p->key, "categorical: each choice is one value, got " + YamlText(c));
        ok = false;
        continue;
      }
      p->choices.push_back(c.Scalar());
      ok = FitsKey(p->line, p->key, "choice " + c.Scalar(), c.Scalar()) && ok;
    }
    return ok;
  }

  // `value` applied to the experiment with the loader's checks (the key's range, its rules).
  bool FitsKey(int line, const std::string& key, const std::string& what,
               const std::string& value) {
    ExperimentConfig copy = base_;
    try {
      ExperimentSchema().ApplyAssignments(copy, {{key, value}}, file_);
    } catch (const ConfigError& e) {
      for (const ConfigIssue& i : e.issues) {
        Issue(line, key, what + " is outside what the key allows: " + i.message);
      }
      return false;
    }
    return true;
  }

  void CheckSeeds(const TuneSettings& s, const YAML::Node& root) {
    const int line = root["seeds"] ? LineOf(root["seeds"]) : 1;
    const std::set<int> report(s.report_seeds.begin(), s.report_seeds.end());
    for (const int seed : s.seeds) {
      const bool project_report = seed >= kFirstReportSeed && seed <= kLastReportSeed;
      if (report.count(seed) != 0 || project_report) {
        Issue(line, "seeds",
              "seed " + std::to_string(seed) +
                  " is a report seed (the project's are 101-110; this space's report_seeds too): "
                  "a study tunes on tuning seeds only, and reports on the others");
      }
    }
    if (std::set<int>(s.seeds.begin(), s.seeds.end()).size() != s.seeds.size())
      Issue(line, "seeds", "a seed is given twice");
  }

  // torque_balance compares each seed with the same seed without the term: the term must be on.
  void CheckObjective(const TuneSpace& space, const YAML::Node& root) {
    if (space.settings.objective != "torque_balance") return;
    const bool tuned = std::any_of(space.params.begin(), space.params.end(),
                                   [](const TuneParam& p) { return p.key == kTorqueWeight; });
    if (!tuned && base_.task.reward.torque_balance == 0.0) {
      Issue(root["objective"] ? LineOf(root["objective"]) : 1, "objective",
            std::string("torque_balance compares each seed with the same seed without the term, "
                        "and the experiment's ") +
                kTorqueWeight + " is 0 and not a parameter: set it, or choose it in `params`");
    }
  }

  std::string file_;
  const ExperimentConfig& base_;
  std::map<std::string, std::string> types_;
  std::vector<ConfigIssue> issues_;
};

}  // namespace

const schema::Schema<TuneSettings>& TuneSettingsSchema() {
  static const schema::Schema<TuneSettings> schema;
  return schema;
}

TuneSpace LoadTuneSpace(const std::string& path, const ExperimentConfig& base) {
  return SpaceReader(path, base).Read();
}

nlohmann::json TuneSpaceJson(const TuneSpace& space) {
  const TuneSettings& s = space.settings;
  nlohmann::json j{{"seeds", s.seeds},
                   {"sampler", s.sampler},
                   {"sampler_seed", s.sampler_seed},
                   {"startup_trials", s.startup_trials},
                   {"pruner", s.pruner},
                   {"pruner_min_evaluations", s.pruner_min_evaluations},
                   {"params", nlohmann::json::array()}};
  // The default objective adds nothing: a tracking space searches as spaces did before the key.
  if (s.objective != "tracking") {
    j["objective"] = s.objective;
    j["min_completion"] = s.min_completion;
  }
  for (const TuneParam& p : space.params) {
    nlohmann::json param{{"key", p.key}, {"distribution", p.distribution}};
    if (p.distribution == "categorical") {
      param["choices"] = p.choices;
    } else {
      param["low"] = p.low;
      param["high"] = p.high;
    }
    j["params"].push_back(param);
  }
  return j;
}

}  // namespace app::lab
