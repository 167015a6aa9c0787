// Every key of the experiment schema, taken from the same declarations as --list-keys: each one
// binds to its field, passes its rules at the default, round-trips through config.yaml, and a bad
// value is reported under that key. Every experiment file of the repository loads.

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "app/lab/experiment.h"

namespace app::lab {
namespace {

namespace fs = std::filesystem;

// experiments/tune/ holds search spaces (gaitlab tune) beside the experiments they tune: a file
// there with a top-level `params:` is a space (tests/app_unit/tune_space_test.cpp loads those).
bool IsSearchSpace(const fs::path& file) {
  if (file.parent_path().filename() != "tune") return false;
  std::ifstream in(file);
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("params:", 0) == 0) return true;
  }
  return false;
}

// The value of `key` in `config`, as --list-keys shows it.
std::string ValueOf(const ExperimentConfig& config, const std::string& key) {
  for (const schema::KeyInfo& k : ExperimentSchema().Keys(config)) {
    if (k.key == key) return k.default_value;
  }
  ADD_FAILURE() << "no key " << key;
  return "";
}

struct Bounds {
  double lo = -1e300, hi = 1e300;
  bool lo_open = true, hi_open = true;
};

// Parses schema::KeyInfo::allowed, `(0, 1]`, `[1, 1e+07]` or `[0, 50] or .nan`; unbounded when
// empty.
Bounds ParseBounds(std::string allowed) {
  Bounds b;
  if (const auto nan = allowed.find(" or .nan"); nan != std::string::npos) allowed.resize(nan);
  if (allowed.size() < 5 || (allowed[0] != '[' && allowed[0] != '(')) return b;
  const auto comma = allowed.find(',');
  b.lo_open = allowed[0] == '(';
  b.hi_open = allowed.back() == ')';
  const std::string lo = allowed.substr(1, comma - 1);
  const std::string hi = allowed.substr(comma + 2, allowed.size() - comma - 3);
  b.lo = lo == "-inf" ? -1e300 : std::stod(lo);
  b.hi = hi == "inf" ? 1e300 : std::stod(hi);
  return b;
}

bool Inside(const Bounds& b, double x) {
  return (b.lo_open ? x > b.lo : x >= b.lo) && (b.hi_open ? x < b.hi : x <= b.hi);
}

std::vector<std::string> Split(const std::string& list) {
  std::vector<std::string> out;
  std::string inner = list.substr(1, list.size() - 2);
  std::stringstream in(inner);
  std::string item;
  while (std::getline(in, item, ',')) {
    const auto first = item.find_first_not_of(' ');
    out.push_back(first == std::string::npos ? "" : item.substr(first));
  }
  return out;
}

std::string Join(const std::vector<std::string>& items) {
  std::string out = "[";
  for (std::size_t i = 0; i < items.size(); ++i) out += (i ? ", " : "") + items[i];
  return out + "]";
}

bool IsInteger(const std::string& type) {
  return type.find("integer") != std::string::npos;
}

// Numbers other than `current` inside the key's range, most natural first.
std::vector<std::string> OtherNumbers(const schema::KeyInfo& k, const std::string& current) {
  const Bounds b = ParseBounds(k.allowed);
  // An unset number (.nan: "follow another key") starts from 0; YAML writes infinity (a limit that
  // is off, as ODrive's vel_integrator_limit by default) as .inf.
  const double x = current.empty() || current == ".nan" ? 0.0
                   : current == ".inf"                  ? INFINITY
                   : current == "-.inf"                 ? -INFINITY
                                                        : std::stod(current);
  std::vector<double> tries = {x * 1.5, x + 1, x * 0.5, x - 1, -x, x + 0.01, x - 0.01};
  if (b.lo > -1e300 && b.hi < 1e300) tries.insert(tries.begin(), 0.5 * (b.lo + b.hi));
  if (!b.lo_open) tries.push_back(b.lo);
  if (!b.hi_open) tries.push_back(b.hi);
  std::vector<std::string> out;
  for (double t : tries) {
    if (IsInteger(k.type)) t = std::round(t);
    if (t == x || !Inside(b, t)) continue;
    std::ostringstream text;
    text.precision(17);
    text << t;
    out.push_back(text.str());
  }
  return out;
}

// Values other than the default that the key's type and range allow.
std::vector<std::string> OtherValues(const schema::KeyInfo& k) {
  if (k.type == "bool") return {k.default_value == "true" ? "false" : "true"};
  const bool list = k.type.rfind("list", 0) == 0;
  const bool strings = k.type == "string" || k.type == "list of strings";
  if (strings) {
    std::vector<std::string> choices;
    std::stringstream in(k.allowed);
    for (std::string c; std::getline(in, c, '|');) {
      c.erase(0, c.find_first_not_of(' '));
      c.erase(c.find_last_not_of(' ') + 1);
      if (!c.empty()) choices.push_back(c);
    }
    if (choices.empty()) return {list ? "[other]" : "other_text"};
    std::vector<std::string> out;
    for (const auto& c : choices) {
      const std::string v = list ? "[" + c + "]" : c;
      if (v != k.default_value) out.push_back(v);
    }
    return out;
  }
  if (!list) return OtherNumbers(k, k.default_value);
  std::vector<std::string> out;
  const std::vector<std::string> elements = Split(k.default_value);
  for (std::size_t i = 0; i < elements.size(); ++i) {
    for (const std::string& other : OtherNumbers(k, elements[i])) {
      std::vector<std::string> changed = elements;
      changed[i] = other;
      out.push_back(Join(changed));
    }
  }
  return out;
}

// Values the key must refuse: of the wrong type, and outside its range.
std::vector<std::string> BadValues(const schema::KeyInfo& k) {
  if (k.type == "bool") return {"maybe", "[true]"};
  if (k.type == "string")
    return k.allowed.empty() ? std::vector<std::string>{"{a: 1}", "[x]"}
                             : std::vector<std::string>{"no_such_choice"};
  if (k.type == "list of strings") return {"no_such_choice_list", "[no_such_choice]"};
  const bool list = k.type.rfind("list", 0) == 0;
  std::vector<std::string> out = {list ? "not_a_list" : "not_a_number"};
  const Bounds b = ParseBounds(k.allowed);
  auto outside = [&](double x) {
    std::ostringstream text;
    text.precision(17);
    text << x;
    if (!list) return text.str();
    std::vector<std::string> elements = Split(k.default_value);
    if (elements.empty()) elements.push_back("0");
    elements[0] = text.str();
    return Join(elements);
  };
  if (b.hi < 1e300) out.push_back(outside(b.hi_open ? b.hi : b.hi + std::max(1.0, std::abs(b.hi))));
  if (b.lo > -1e300)
    out.push_back(outside(b.lo_open ? b.lo : b.lo - std::max(1.0, std::abs(b.lo))));
  if (k.type.find("list of 3") == 0) out.push_back("[1, 2]");  // the wrong length
  return out;
}

TEST(ExperimentKeysTest, DefaultsPassEveryRule) {
  EXPECT_NO_THROW(ExperimentSchema().LoadDefaults());
  EXPECT_NO_THROW(base::Check(ExperimentConfig{}));
}

TEST(ExperimentKeysTest, EveryKeyBindsAndRoundTripsThroughConfigYaml) {
  const schema::Schema<ExperimentConfig>& schema = ExperimentSchema();
  const std::vector<schema::KeyInfo> keys = schema.Keys();
  ASSERT_GT(keys.size(), 150u);
  const fs::path dir = fs::path(::testing::TempDir()) / "experiment_keys_round_trip";
  fs::create_directories(dir);
  const std::string defaults_yaml = schema.Emit(ExperimentConfig{});
  std::map<std::string, std::string> defaults;
  for (const schema::KeyInfo& k : keys) defaults[k.key] = k.default_value;
  for (const schema::KeyInfo& k : keys) {
    // Its default, set explicitly, changes nothing.
    EXPECT_EQ(schema.Emit(schema.LoadDefaults({k.key + "=" + k.default_value}).config),
              defaults_yaml)
        << k.key;
    // A choice of one (sim.engine while Box2D is the only engine) has no other value to take: its
    // default, set above, is all it can bind.
    if (k.type == "string" && !k.allowed.empty() && k.allowed.find('|') == std::string::npos &&
        k.allowed == k.default_value) {
      continue;
    }
    // Another valid value lands in this key's field only and survives config.yaml.
    bool bound = false;
    for (const std::string& value : OtherValues(k)) {
      std::optional<ExperimentConfig> loaded;
      try {
        loaded = schema.LoadDefaults({k.key + "=" + value}).config;
      } catch (const schema::ConfigError&) {
        continue;  // in range, but against a rule that ties it to another key: try the next
      }
      const std::string shown = ValueOf(*loaded, k.key);
      EXPECT_NE(shown, k.default_value) << k.key << " did not take " << value;
      for (const schema::KeyInfo& other : schema.Keys(*loaded)) {
        if (other.key != k.key) {
          EXPECT_EQ(other.default_value, defaults[other.key])
              << "setting " << k.key << " changed " << other.key;
        }
      }
      const fs::path file = dir / "config.yaml";
      std::ofstream(file) << schema.Emit(*loaded, "round_trip");
      const ExperimentConfig reloaded = schema.Load(file.string()).config;
      EXPECT_EQ(ValueOf(reloaded, k.key), shown) << k.key;
      EXPECT_EQ(schema.Emit(reloaded, "round_trip"), schema.Emit(*loaded, "round_trip")) << k.key;
      bound = true;
      break;
    }
    EXPECT_TRUE(bound) << k.key << ": no other valid value bound (tried " << OtherValues(k).size()
                       << ")";
  }
  fs::remove_all(dir);
}

TEST(ExperimentKeysTest, EveryBadValueIsReportedUnderItsKey) {
  const schema::Schema<ExperimentConfig>& schema = ExperimentSchema();
  for (const schema::KeyInfo& k : schema.Keys()) {
    for (const std::string& bad : BadValues(k)) {
      try {
        schema.LoadDefaults({k.key + "=" + bad});
        ADD_FAILURE() << k.key << " accepted " << bad;
      } catch (const schema::ConfigError& e) {
        EXPECT_EQ(e.key, k.key) << k.key << "=" << bad << ": " << e.what();
        EXPECT_EQ(e.file, "--set");
        EXPECT_NE(std::string(e.what()).find("expected"), std::string::npos) << e.what();
      }
    }
  }
}

TEST(ExperimentKeysTest, EveryRuleNamesTheKeyItIsAbout) {
  // Values each in range, but breaking a rule that ties two keys together.
  const std::vector<std::pair<std::vector<std::string>, std::string>> cases = {
      {{"limb.joint_lower_deg=[100, -165, -120]", "limb.joint_upper_deg=[90, 5, 120]"},
       "limb.joint_lower_deg"},
      {{"terrain.ramp_run_m=0.08"}, "terrain.ramp_run_m"},
      {{"dqn.replay_capacity=10"}, "dqn.replay_capacity"},
      {{"dqn.epsilon_decay=exponential", "dqn.epsilon_end=0"}, "dqn.epsilon_end"},
      {{"actions.levels_rad_s=[0.3, 0.3]"}, "actions.levels_rad_s"},
      {{"actions.levels_rad_s=[-6, 0, 6]"}, "actions.levels_rad_s"},
      {{"ramp.x_margin_m=0.1"}, "ramp.x_margin_m"},
      {{"task.home_hint_deg=[30, -60, 130]"}, "task.home_hint_deg"},
      {{"gait.type=points"}, "gait.points_file"},
      {{"sim.link_radius_m=0.045"}, "sim.link_radius_m"},
      {{"real.can_id=[1, 1, 3]"}, "real.can_id"},
      {{"real.can_id=[1, 2, 3]", "real.master_can_id=2"}, "real.can_id"},
      {{"motor.direction=[1, 0, 1]"}, "motor.direction"},
      {{"real.soft_lower_deg=[-85, 10, -115]"}, "real.soft_lower_deg"},
      {{"motor.gear_ratio=[9, 1, 1]"}, "real.soft_lower_deg"},
      {{"motor.gear_ratio=[12, 1, 1]", "real.soft_lower_deg=[-50, -160, -115]",
        "real.soft_upper_deg=[50, 0, 115]"},
       "limb.velocity_limit_rad_s"},
      {{"motor.kd_nm_s_per_rad=[4, 6, 4]"}, "motor.kd_nm_s_per_rad"},
      {{"motor.kp_nm_per_rad=[10, 20, 600]"}, "motor.kp_nm_per_rad"},
      {{"real.homing_speed_rad_s=8"}, "real.homing_speed_rad_s"},
      {{"motor.t_min_nm=17.99999999"}, "motor.t_min_nm"},  // 18 as a float
      {{"randomize.payload_scale=[1.2, 0.8]"}, "randomize.payload_scale"},
  };
  for (const auto& [sets, key] : cases) {
    try {
      ExperimentSchema().LoadDefaults(sets);
      ADD_FAILURE() << sets.front() << " was accepted";
    } catch (const schema::ConfigError& e) {
      EXPECT_EQ(e.key, key) << e.what();
    }
  }
  // A sim-only control period the real limb could not run at is fine in simulation.
  EXPECT_NO_THROW(ExperimentSchema().LoadDefaults({"sim.control_period_s=0.0005"}));
}

// The actuator keys moved to the motor section (one motor model for the simulation, the emulator
// and the real limb): the old keys name the new ones.
TEST(ExperimentKeysTest, MovedMotorKeysNameTheirNewKey) {
  const std::vector<std::pair<std::string, std::string>> moved{
      {"sim.actuator.kp_nm_per_rad=[1, 1, 1]", "motor.kp_nm_per_rad"},
      {"sim.actuator.bias_feedforward=false", "motor.bias_feedforward"},
      {"limb.torque_limit_nm=40", "motor.torque_limit_nm"},
      {"real.kd_nm_s_per_rad=[4, 4, 4]", "motor.kd_nm_s_per_rad"},
      {"real.gear_ratio=[1, 1, 1]", "motor.gear_ratio"},
      {"real.motor.t_max_nm=18", "motor.t_max_nm"},
  };
  for (const auto& [set, new_key] : moved) {
    try {
      ExperimentSchema().LoadDefaults({set});
      ADD_FAILURE() << set << " was accepted";
    } catch (const schema::ConfigError& e) {
      EXPECT_EQ(e.key, set.substr(0, set.find('='))) << e.what();
      EXPECT_NE(std::string(e.what()).find("did you mean '" + new_key + "'?"), std::string::npos)
          << e.what();
    }
  }
}

// A run folder's config.yaml written before the figures were sized in mm and pt (the reference
// run's, as it was) still loads for `gaitlab eval` and `compare`: each pixel-size key is ignored
// with a warning naming its file, line and what to use instead; every other key keeps its value.
TEST(ExperimentKeysTest, AConfigYamlWithThePixelSizeKeysStillLoads) {
  const std::string path =
      std::string(GAITLAB_SOURCE_DIR) + "/tests/app_unit/fixtures/config_before_pt_sizes.yaml";
  const schema::Experiment<ExperimentConfig> old = LoadExperiment(path, {});
  const std::vector<std::string> retired{"scale",
                                         "supersample",
                                         "line_width_px",
                                         "thin_line_px",
                                         "marker_radius_px",
                                         "font_scale",
                                         "label_font_factor",
                                         "title_font_factor",
                                         "padding_px",
                                         "tick_length_px",
                                         "panel_width_px",
                                         "panel_height_px"};
  ASSERT_EQ(old.warnings.size(), retired.size());
  for (std::size_t i = 0; i < retired.size(); ++i) {
    EXPECT_EQ(old.warnings[i].rfind(path + ":", 0), 0u) << old.warnings[i];
    EXPECT_NE(old.warnings[i].find("render." + retired[i] + " is retired and ignored"),
              std::string::npos)
        << old.warnings[i];
  }
  EXPECT_NE(old.warnings[2].find("use render.line_width_pt"), std::string::npos) << old.warnings[2];
  EXPECT_NE(old.warnings[10].find("use render.width_mm"), std::string::npos) << old.warnings[10];
  // The keys that still act keep the file's values (video_every_n_steps 2, not the default 4), the
  // retired ones leave the new sizes at their defaults.
  EXPECT_EQ(old.config.render.video_every_n_steps, 2);
  EXPECT_EQ(old.config.render.style.video_width_px, 1280);
  EXPECT_EQ(old.config.render.style.line_width_pt, render::PlotStyle{}.line_width_pt);
  EXPECT_EQ(old.name, "quickstart");
  // From the command line too; but a sweep over a retired key would run identical variants.
  EXPECT_EQ(ExperimentSchema().LoadDefaults({"render.scale=2"}).warnings.size(), 1u);
  try {
    ExperimentSchema().LoadDefaults({"sweep.render.scale=[1, 2]"});
    ADD_FAILURE() << "a sweep over a retired key was accepted";
  } catch (const schema::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("cannot sweep: retired key"), std::string::npos)
        << e.what();
  }
}

TEST(ExperimentKeysTest, EveryExperimentFileLoads) {
  int files = 0;
  for (const auto& entry :
       fs::recursive_directory_iterator(fs::path(GAITLAB_SOURCE_DIR) / "experiments")) {
    if (entry.path().extension() != ".yaml" || IsSearchSpace(entry.path())) continue;
    ++files;
    EXPECT_NO_THROW(LoadExperiment(entry.path().string(), {})) << entry.path();
  }
  EXPECT_GE(files, 10);
}

// The config.yaml of every run a sweep makes loads back as the same experiment, so that `gaitlab
// eval` can re-grade any sweep member (issue 24).
TEST(ExperimentKeysTest, EverySweepMembersConfigYamlLoadsBack) {
  const fs::path dir = fs::path(::testing::TempDir()) / "sweep_member_round_trip";
  fs::create_directories(dir);
  int members = 0;
  for (const auto& entry :
       fs::recursive_directory_iterator(fs::path(GAITLAB_SOURCE_DIR) / "experiments")) {
    if (entry.path().extension() != ".yaml" || IsSearchSpace(entry.path())) continue;
    const schema::Experiment<ExperimentConfig> experiment =
        LoadExperiment(entry.path().string(), {});
    std::vector<schema::SweepVariant> variants = experiment.sweep;
    if (variants.empty()) variants.push_back({"default", {}});
    for (const schema::SweepVariant& v : variants) {
      const schema::Experiment<ExperimentConfig> member = SweepMember(experiment, v);
      const std::string yaml = EmitExperiment(member);
      const fs::path file = dir / "config.yaml";
      std::ofstream(file) << yaml;
      schema::Experiment<ExperimentConfig> reloaded;
      ASSERT_NO_THROW(reloaded = LoadExperiment(file.string(), {}))
          << entry.path() << " member " << member.name;
      EXPECT_EQ(reloaded.name, member.name);
      EXPECT_EQ(EmitExperiment(reloaded), yaml) << member.name;
      ++members;
    }
  }
  EXPECT_GE(members, 100);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace app::lab
