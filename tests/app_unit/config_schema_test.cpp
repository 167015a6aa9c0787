#include "app/schema/config_schema.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>

#include <gtest/gtest.h>

namespace app::schema {
namespace {

namespace fs = std::filesystem;

// A small root struct shaped like the real experiment: nested sections, every supported field type.
struct DqnSection {
  double lr = 1e-3;
  std::vector<int> hidden{64, 64};
  int batch_size = 32;
  std::uint64_t replay_capacity = 100000;

  template <class V>
  void Describe(V& v) {
    v.Field("lr", lr, "1", Range::LeftOpen(0, 1), "Adam step size");
    v.Field("hidden", hidden, "", Range::Closed(1, 4096), "hidden layer widths");
    v.Field("batch_size", batch_size, "", Range::Closed(1, 4096), "minibatch size");
    v.Field("replay_capacity", replay_capacity, "", Range::AtLeast(1), "replay memory size");
  }
  void Validate() const {
    base::Require(static_cast<std::uint64_t>(batch_size) <= replay_capacity, replay_capacity,
                  "at least {}", batch_size);
  }
};
struct LoadSection {
  double mass_kg = 0.0;
  std::string mode = "fused";

  template <class V>
  void Describe(V& v) {
    v.Field("mass_kg", mass_kg, "kg", Range::Closed(0, 50), "payload at the endpoint");
    v.Choice("mode", mode, {"fused", "force"}, "how the payload acts");
  }
};
struct LimbSection {
  std::array<double, 3> link_length_m{0.20, 0.20, 0.08};
  bool self_collide = true;
  std::array<int, 3> can_id{1, 2, 3};

  template <class V>
  void Describe(V& v) {
    v.Field("link_length_m", link_length_m, "m", Range::LeftOpen(0, 2), "link lengths hip to foot");
    v.Flag("self_collide", self_collide, "links collide with each other");
    v.Field("can_id", can_id, "", Range::Closed(1, 255), "motor ids");
  }
};
struct TestRoot {
  std::int64_t seed = 1;
  DqnSection dqn;
  LoadSection load;
  LimbSection limb;
  std::vector<std::string> tags;
  std::vector<double> levels_rad_s{-0.5, 0.0, 0.5};
  std::string note = "plain";
  double old_named = 0.0;

  template <class V>
  void Describe(V& v) {
    v.Field("seed", seed, "", Range::AtLeast(0), "seed of every generator");
    v.Section("dqn", dqn);
    v.Section("load", load);
    v.Section("limb", limb);
    v.Choice("tags", tags, {"paper", "fig5", "fig6", "probe"}, "labels of the run");
    v.Field("levels_rad_s", levels_rad_s, "rad/s", Range::Closed(-5, 5), "joint speed levels");
    v.Text("note", note, "free text");
    v.Field("new.name", old_named, "1", Range::Any(), "a key that was renamed");
    v.Renamed("old.name", "new.name");
  }
};

bool operator==(const TestRoot& a, const TestRoot& b) {
  return a.seed == b.seed && a.dqn.lr == b.dqn.lr && a.dqn.hidden == b.dqn.hidden &&
         a.dqn.batch_size == b.dqn.batch_size && a.dqn.replay_capacity == b.dqn.replay_capacity &&
         a.load.mass_kg == b.load.mass_kg && a.load.mode == b.load.mode &&
         a.limb.link_length_m == b.limb.link_length_m &&
         a.limb.self_collide == b.limb.self_collide && a.limb.can_id == b.limb.can_id &&
         a.tags == b.tags && a.levels_rad_s == b.levels_rad_s && a.note == b.note &&
         a.old_named == b.old_named;
}

Schema<TestRoot> MakeSchema() {
  return Schema<TestRoot>();
}

std::string Fixture(const std::string& name) {
  return std::string(GAITLAB_SOURCE_DIR) + "/tests/app_unit/fixtures/" + name;
}

// Loads and returns the error, failing the test if none is thrown.
ConfigError LoadError(const std::string& path, const std::vector<std::string>& overrides = {}) {
  try {
    MakeSchema().Load(path, overrides);
  } catch (const ConfigError& e) {
    return e;
  }
  ADD_FAILURE() << "no ConfigError loading " << path;
  return ConfigError("", 0, "", "none");
}

// A fresh folder under the test temp dir, for files a test writes itself.
fs::path TempFolder(const std::string& name) {
  const fs::path dir = fs::path(::testing::TempDir()) / ("config_schema_" + name);
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

void WriteFile(const fs::path& path, const std::string& text) {
  std::ofstream out(path);
  out << text;
}

TEST(ConfigSchemaTest, EmptyFileGivesDefaults) {
  const auto loaded = MakeSchema().Load(Fixture("empty.yaml"));
  EXPECT_TRUE(loaded.config == TestRoot{});
  EXPECT_EQ(loaded.name, "empty");  // the file's stem when `name:` is absent
  EXPECT_TRUE(loaded.sweep.empty());
  EXPECT_TRUE(loaded.compare.empty());
}

TEST(ConfigSchemaTest, DefaultsWithOverridesNeedNoFile) {
  const auto s = MakeSchema();
  const auto loaded = s.LoadDefaults({"dqn.lr=0.5"});
  TestRoot expected;
  expected.dqn.lr = 0.5;
  EXPECT_TRUE(loaded.config == expected);
  EXPECT_EQ(loaded.name, "defaults");
  EXPECT_TRUE(loaded.files.empty());
  try {
    s.LoadDefaults({"dqn.replay_capacity=4"});
    ADD_FAILURE() << "the validator should reject a replay memory smaller than a batch";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.file, "--set");
    EXPECT_EQ(e.key, "dqn.replay_capacity");
  }
}

TEST(ConfigSchemaTest, ValidFileFillsEveryField) {
  const auto loaded = MakeSchema().Load(Fixture("valid.yaml"));
  const TestRoot& r = loaded.config;
  EXPECT_EQ(loaded.name, "valid_run");
  EXPECT_EQ(loaded.description, "every section once");
  EXPECT_EQ(r.seed, 42);
  EXPECT_EQ(r.dqn.lr, 3e-4);
  EXPECT_EQ(r.dqn.hidden, (std::vector<int>{128, 128}));
  EXPECT_EQ(r.dqn.batch_size, 64);
  EXPECT_EQ(r.load.mass_kg, 3.0);  // an integer is fine for a number key
  EXPECT_EQ(r.load.mode, "force");
  EXPECT_EQ(r.limb.link_length_m, (std::array<double, 3>{0.25, 0.2, 0.1}));  // a dotted key
  EXPECT_EQ(r.tags, (std::vector<std::string>{"paper", "fig5"}));
  // Silent keys keep their defaults.
  EXPECT_EQ(r.dqn.replay_capacity, TestRoot{}.dqn.replay_capacity);
  EXPECT_EQ(r.levels_rad_s, TestRoot{}.levels_rad_s);
}

TEST(ConfigSchemaTest, NameIsAnExperimentsOrASweepMembers) {
  const fs::path dir = TempFolder("names");
  for (const std::string name :
       {"robust", "robust/seed=101", "table1/load.mass_kg=3,seed=1", "a/b/c", "x_1.2-3"}) {
    WriteFile(dir / "x.yaml", "name: '" + name + "'\n");
    EXPECT_EQ(MakeSchema().Load((dir / "x.yaml").string()).name, name);
  }
  for (const std::string name : {"../up", "a/../b", "a/.hidden", "a//b", "/abs", "a b", "a/"}) {
    WriteFile(dir / "x.yaml", "name: '" + name + "'\n");
    const ConfigError e = LoadError((dir / "x.yaml").string());
    EXPECT_EQ(e.key, "name") << name;
    EXPECT_NE(std::string(e.what()).find("NAME/VARIANT"), std::string::npos) << e.what();
  }
}

TEST(ConfigSchemaTest, UnknownKeyNamesLineAndSuggestion) {
  const ConfigError e = LoadError(Fixture("unknown_key.yaml"));
  ASSERT_EQ(e.issues.size(), 1u);
  EXPECT_EQ(e.file, Fixture("unknown_key.yaml"));
  EXPECT_EQ(e.line, 4);
  EXPECT_EQ(e.key, "dqn.lrr");
  EXPECT_NE(std::string(e.what()).find("did you mean 'dqn.lr'?"), std::string::npos) << e.what();
  EXPECT_EQ(std::string(e.what()).rfind(Fixture("unknown_key.yaml") + ":4: key 'dqn.lrr'", 0), 0u)
      << e.what();
}

TEST(ConfigSchemaTest, SuggestionsCoverSpellingsAbbreviationsAndSections) {
  const auto s = MakeSchema();
  EXPECT_EQ(s.Suggest("dqn.lrr"), "dqn.lr");
  EXPECT_EQ(s.Suggest("dqn.learning_rate"), "dqn.lr");
  EXPECT_EQ(s.Suggest("dqn.batch"), "dqn.batch_size");
  EXPECT_EQ(s.Suggest("dqn.bacth_size"), "dqn.batch_size");
  EXPECT_EQ(s.Suggest("limb.mass_kg"), "load.mass_kg");
  EXPECT_EQ(s.Suggest("extend"), "extends");
  EXPECT_EQ(s.Suggest("zzz.qqq"), "");
}

TEST(ConfigSchemaTest, UnknownSectionIsOneError) {
  const fs::path dir = TempFolder("unknown_section");
  WriteFile(dir / "x.yaml", "dqnn:\n  lr: 0.1\n  batch_size: 4\n");
  const ConfigError e = LoadError((dir / "x.yaml").string());
  ASSERT_EQ(e.issues.size(), 1u) << e.what();
  EXPECT_EQ(e.key, "dqnn");
  EXPECT_EQ(e.line, 1);
  EXPECT_NE(std::string(e.what()).find("did you mean 'dqn'?"), std::string::npos) << e.what();
}

TEST(ConfigSchemaTest, WrongTypesSayWhatWasExpected) {
  const ConfigError e = LoadError(Fixture("wrong_type.yaml"));
  // `yes` is a YAML bool, so only the two numbers are wrong.
  ASSERT_EQ(e.issues.size(), 2u) << e.what();
  EXPECT_EQ(e.issues[0].key, "dqn.lr");
  EXPECT_EQ(e.issues[0].line, 2);
  EXPECT_EQ(e.issues[0].message, "expected a number in (0, 1], got fast");
  EXPECT_EQ(e.issues[1].key, "dqn.batch_size");
  EXPECT_EQ(e.issues[1].line, 3);
  EXPECT_EQ(e.issues[1].message, "expected an integer in [1, 4096], got 1.5");
}

TEST(ConfigSchemaTest, QuotedNumberIsAString) {
  const ConfigError e = LoadError(Fixture("empty.yaml"), {"dqn.lr=\"0.1\""});
  ASSERT_EQ(e.issues.size(), 1u);
  EXPECT_EQ(e.file, "--set");
  EXPECT_EQ(e.issues[0].message, "expected a number in (0, 1], got \"0.1\"");
}

TEST(ConfigSchemaTest, OutOfRangeGivesRangeAndUnit) {
  const ConfigError e = LoadError(Fixture("out_of_range.yaml"));
  EXPECT_EQ(std::string(e.what()),
            Fixture("out_of_range.yaml") + ":2: key 'dqn.lr': expected a number in (0, 1], got -3");
  const ConfigError mass = LoadError(Fixture("empty.yaml"), {"load.mass_kg=60"});
  EXPECT_EQ(mass.issues[0].message, "expected a number in [0, 50] kg, got 60");
}

TEST(ConfigSchemaTest, RangeBoundsAreExactAndNonFiniteRejected) {
  const auto s = MakeSchema();
  EXPECT_EQ(s.Load(Fixture("empty.yaml"), {"dqn.lr=1"}).config.dqn.lr, 1.0);  // closed at 1
  EXPECT_THROW(s.Load(Fixture("empty.yaml"), {"dqn.lr=0"}), ConfigError);     // open at 0
  EXPECT_THROW(s.Load(Fixture("empty.yaml"), {"dqn.lr=.nan"}), ConfigError);
  EXPECT_THROW(s.Load(Fixture("empty.yaml"), {"load.mass_kg=.inf"}), ConfigError);
  EXPECT_THROW(s.Load(Fixture("empty.yaml"), {"seed=-1"}), ConfigError);
  // 2^31 does not fit an int field even though the range alone would not catch a huge batch.
  EXPECT_THROW(s.Load(Fixture("empty.yaml"), {"dqn.batch_size=2147483648"}), ConfigError);
  EXPECT_THROW(s.Load(Fixture("empty.yaml"), {"dqn.replay_capacity=-5"}), ConfigError);
  // A whole number in float notation is that integer.
  EXPECT_EQ(s.Load(Fixture("empty.yaml"), {"dqn.replay_capacity=2e6"}).config.dqn.replay_capacity,
            2000000u);
  EXPECT_EQ(s.Load(Fixture("empty.yaml"), {"dqn.batch_size=64.0"}).config.dqn.batch_size, 64);
  EXPECT_THROW(s.Load(Fixture("empty.yaml"), {"dqn.replay_capacity=1e300"}), ConfigError);

  EXPECT_TRUE(Range::Closed(-std::numeric_limits<double>::infinity(), 0)
                  .Contains(-std::numeric_limits<double>::infinity()));
  EXPECT_FALSE(Range::Any().Contains(std::numeric_limits<double>::infinity()));
  EXPECT_FALSE(Range::Any().Contains(std::nan("")));
  EXPECT_EQ(Range::LeftOpen(0, 1).ToString(), "(0, 1]");
  EXPECT_EQ(Range::AtLeast(0.5).ToString(), "[0.5, inf)");
}

TEST(ConfigSchemaTest, BadChoiceListsChoices) {
  const ConfigError e = LoadError(Fixture("bad_choice.yaml"));
  ASSERT_EQ(e.issues.size(), 1u);
  EXPECT_EQ(e.line, 2);
  EXPECT_EQ(e.key, "load.mode");
  EXPECT_EQ(e.issues[0].message, "expected one of fused | force, got glued");
  const ConfigError tags = LoadError(Fixture("empty.yaml"), {"tags=[paper, fig9]"});
  EXPECT_NE(std::string(tags.what()).find("element 2 is fig9"), std::string::npos) << tags.what();
}

TEST(ConfigSchemaTest, SeveralErrorsReportedTogetherInLineOrder) {
  const ConfigError e = LoadError(Fixture("several_errors.yaml"));
  ASSERT_EQ(e.issues.size(), 5u) << e.what();
  const std::vector<std::pair<int, std::string>> expected = {{3, "dqn.lr"},
                                                             {4, "dqn.hiden"},
                                                             {6, "load.mass_kg"},
                                                             {7, "load.mode"},
                                                             {9, "limb.link_length_m"}};
  for (std::size_t i = 0; i < expected.size(); ++i) {
    EXPECT_EQ(e.issues[i].line, expected[i].first) << i;
    EXPECT_EQ(e.issues[i].key, expected[i].second) << i;
  }
  EXPECT_NE(e.issues[1].message.find("did you mean 'dqn.hidden'?"), std::string::npos);
  EXPECT_EQ(e.issues[4].message,
            "expected a list of 3 numbers, each in (0, 2] m, got [0.2, 0.2] (2 elements)");
  // One line per mistake in what().
  const std::string what = e.what();
  EXPECT_EQ(std::count(what.begin(), what.end(), '\n'), 4);
}

TEST(ConfigSchemaTest, MappingAndScalarMixUps) {
  const fs::path dir = TempFolder("mixups");
  WriteFile(dir / "x.yaml", "dqn:\n  lr:\n    value: 0.1\nload: 3\n");
  const ConfigError e = LoadError((dir / "x.yaml").string());
  ASSERT_EQ(e.issues.size(), 2u) << e.what();
  EXPECT_EQ(e.issues[0].key, "dqn.lr");
  EXPECT_EQ(e.issues[0].message, "expected a number in (0, 1], got a mapping");
  EXPECT_EQ(e.issues[1].key, "load");
  EXPECT_EQ(e.issues[1].line, 4);
  EXPECT_NE(e.issues[1].message.find("is a section"), std::string::npos);
}

TEST(ConfigSchemaTest, BadListElementNamesItsOwnLine) {
  const fs::path dir = TempFolder("block_list");
  WriteFile(dir / "x.yaml", "levels_rad_s:\n  - -0.5\n  - 0\n  - 9\n");
  const ConfigError e = LoadError((dir / "x.yaml").string());
  ASSERT_EQ(e.issues.size(), 1u) << e.what();
  EXPECT_EQ(e.line, 4);
  EXPECT_EQ(e.issues[0].message,
            "expected a list of numbers, each in [-5, 5] rad/s, got [-0.5, 0, 9] (element 3 is 9)");
}

TEST(ConfigSchemaTest, DuplicateKeyInOneFile) {
  const fs::path dir = TempFolder("duplicate");
  WriteFile(dir / "x.yaml", "dqn:\n  lr: 0.1\ndqn.lr: 0.2\n");
  const ConfigError e = LoadError((dir / "x.yaml").string());
  ASSERT_EQ(e.issues.size(), 1u) << e.what();
  EXPECT_EQ(e.line, 3);
  EXPECT_EQ(e.issues[0].message, "given twice (first at line 2)");
}

TEST(ConfigSchemaTest, MissingFileAndSyntaxError) {
  const ConfigError missing = LoadError(Fixture("no_such_file.yaml"));
  EXPECT_EQ(missing.file, Fixture("no_such_file.yaml"));
  EXPECT_EQ(missing.line, 0);
  const ConfigError syntax = LoadError(Fixture("syntax_error.yaml"));
  EXPECT_EQ(syntax.file, Fixture("syntax_error.yaml"));
  EXPECT_GE(syntax.line, 3);  // yaml-cpp notices the unclosed list at line 3 or after it
  EXPECT_NE(std::string(syntax.what()).find("YAML syntax error"), std::string::npos);
}

TEST(ConfigSchemaTest, MissingExtendsFileNamesItAndTheLine) {
  const ConfigError e = LoadError(Fixture("missing_base.yaml"));
  ASSERT_EQ(e.issues.size(), 1u);
  EXPECT_EQ(e.file, Fixture("missing_base.yaml"));
  EXPECT_EQ(e.line, 1);
  EXPECT_EQ(e.key, "extends");
  EXPECT_NE(std::string(e.what()).find("does_not_exist.yaml"), std::string::npos);
}

TEST(ConfigSchemaTest, ExtendsMergesDepthFirstLaterWins) {
  const auto loaded = MakeSchema().Load(Fixture("child.yaml"));
  const TestRoot& r = loaded.config;
  EXPECT_EQ(r.seed, 10);           // only base_a sets it
  EXPECT_EQ(r.dqn.lr, 0.2);        // base_b extends base_a and wins over it
  EXPECT_EQ(r.dqn.batch_size, 8);  // the extending file wins over base_b
  EXPECT_EQ(r.load.mass_kg, 7.0);  // base_c comes after base_b in the list
  EXPECT_EQ(r.load.mode, "force");
  EXPECT_EQ(loaded.sweep.size(), 2u);  // a base's sweep is inherited
  EXPECT_EQ(loaded.name, "child");     // but not its name
  EXPECT_EQ(loaded.description, "");
  ASSERT_EQ(loaded.files.size(), 4u);
  EXPECT_EQ(loaded.files.front(), Fixture("child.yaml"));
  EXPECT_EQ(loaded.files.back(), Fixture("base_c.yaml"));
}

TEST(ConfigSchemaTest, ExtendsCycleIsReported) {
  const ConfigError e = LoadError(Fixture("cycle_a.yaml"));
  ASSERT_EQ(e.issues.size(), 1u) << e.what();
  EXPECT_EQ(e.key, "extends");
  EXPECT_NE(std::string(e.what()).find("cycle_a.yaml -> cycle_b.yaml -> cycle_a.yaml"),
            std::string::npos)
      << e.what();
}

TEST(ConfigSchemaTest, SetOverridesNestedKeysWithYamlValues) {
  const auto loaded = MakeSchema().Load(
      Fixture("valid.yaml"), {"dqn.hidden=[32, 16, 8]", "load.mass_kg = 4.5", "name=other"});
  EXPECT_EQ(loaded.config.dqn.hidden, (std::vector<int>{32, 16, 8}));
  EXPECT_EQ(loaded.config.load.mass_kg, 4.5);
  EXPECT_EQ(loaded.config.dqn.lr, 3e-4);  // the file's value where --set is silent
  EXPECT_EQ(loaded.name, "other");
  // A mapping value sets the keys below it.
  const auto mapped = MakeSchema().Load(Fixture("empty.yaml"), {"load={mass_kg: 2, mode: force}"});
  EXPECT_EQ(mapped.config.load.mass_kg, 2.0);
  EXPECT_EQ(mapped.config.load.mode, "force");
}

TEST(ConfigSchemaTest, BadSetIsReportedWithItsKey) {
  const ConfigError e = LoadError(Fixture("empty.yaml"), {"dqn.lr", "dqn.lrr=0.1", "seed=[1"});
  ASSERT_EQ(e.issues.size(), 3u) << e.what();
  for (const auto& issue : e.issues) EXPECT_EQ(issue.file, "--set");
  EXPECT_EQ(e.issues[0].message, "expected KEY=VALUE, got 'dqn.lr'");
  EXPECT_EQ(e.issues[1].key, "dqn.lrr");
  EXPECT_NE(e.issues[1].message.find("did you mean 'dqn.lr'?"), std::string::npos);
  EXPECT_EQ(e.issues[2].key, "seed");
  EXPECT_EQ(e.issues[0].ToString(), "--set: key 'dqn.lr': expected KEY=VALUE, got 'dqn.lr'");
}

TEST(ConfigSchemaTest, ValidatorErrorPointsAtTheKeyItNames) {
  const fs::path dir = TempFolder("validator");
  WriteFile(dir / "x.yaml", "seed: 1\ndqn:\n  replay_capacity: 10\n  batch_size: 64\n");
  const ConfigError e = LoadError((dir / "x.yaml").string());
  ASSERT_EQ(e.issues.size(), 1u) << e.what();
  // The rule is about the replay memory: the error is at its key and line, and names the other.
  EXPECT_EQ(e.key, "dqn.replay_capacity");
  EXPECT_EQ(e.line, 3);
  EXPECT_EQ(e.issues[0].message, "expected at least dqn.batch_size, got 10");
}

// A root with list-length bounds and a renamed key.
struct CountedRoot {
  std::vector<int> hidden{64, 64};
  std::array<int, 3> ids{1, 2, 3};
  double gain = 1.0;
  template <class V>
  void Describe(V& v) {
    v.Field("net.hidden", hidden, "1", Range::Closed(1, 4096), "widths", base::Count{1, 3});
    v.Field("ids", ids, "", Range::Closed(1, 255), "ids");
    v.Field("motor.gain", gain, "1", Range::Above(0), "a gain");
    v.Renamed("sim.actuator.gain", "motor.gain");
  }
};

TEST(ConfigSchemaTest, ListLengthsAndIntegerArraysAreChecked) {
  const Schema<CountedRoot> s;
  EXPECT_EQ(s.LoadDefaults({"net.hidden=[8, 8, 8]"}).config.hidden, (std::vector<int>{8, 8, 8}));
  EXPECT_EQ(s.LoadDefaults({"ids=[4, 5, 6]"}).config.ids, (std::array<int, 3>{4, 5, 6}));
  auto message = [&](const std::string& set) {
    try {
      s.LoadDefaults({set});
    } catch (const ConfigError& e) {
      return e.issues.front().message;
    }
    return std::string();
  };
  EXPECT_EQ(message("net.hidden=[]"),
            "expected a list of 1 to 3 integers, each in [1, 4096], got [] (0 elements)");
  EXPECT_EQ(message("ids=[1, 2]"),
            "expected a list of 3 integers, each in [1, 255], got [1, 2] (2 elements)");
  EXPECT_EQ(message("ids=[1, 2, 1.5]"),
            "expected a list of 3 integers, each in [1, 255], got [1, 2, 1.5] (element 3 is 1.5)");
  EXPECT_EQ(s.Keys()[1].type, "list of 3 integers");
}

TEST(ConfigSchemaTest, ARenamedKeyNamesItsNewName) {
  const Schema<CountedRoot> s;
  try {
    s.LoadDefaults({"sim.actuator.gain=2"});
    FAIL() << "an old key was accepted";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.key, "sim.actuator.gain");
    EXPECT_EQ(e.issues.front().message, "unknown key: it was renamed, did you mean 'motor.gain'?");
  }
  EXPECT_EQ(s.Suggest("sim.actuator.gain"), "motor.gain");
}

TEST(ConfigSchemaTest, SweepExpandsTheCartesianProduct) {
  const auto loaded = MakeSchema().Load(Fixture("sweep.yaml"));
  ASSERT_EQ(loaded.sweep.size(), 6u);
  const std::vector<std::string> names = {"load.mass_kg=3,seed=1",   "load.mass_kg=3,seed=2",
                                          "load.mass_kg=3,seed=3",   "load.mass_kg=4.5,seed=1",
                                          "load.mass_kg=4.5,seed=2", "load.mass_kg=4.5,seed=3"};
  for (std::size_t i = 0; i < names.size(); ++i) EXPECT_EQ(loaded.sweep[i].name, names[i]);
  EXPECT_EQ(loaded.sweep[4].assignments,
            (std::vector<Assignment>{{"load.mass_kg", "4.5"}, {"seed", "2"}}));

  // Applying a variant changes exactly its keys.
  TestRoot variant = loaded.config;
  MakeSchema().ApplyAssignments(variant, loaded.sweep[4].assignments);
  EXPECT_EQ(variant.load.mass_kg, 4.5);
  EXPECT_EQ(variant.seed, 2);
  variant.load.mass_kg = loaded.config.load.mass_kg;
  variant.seed = loaded.config.seed;
  EXPECT_TRUE(variant == loaded.config);

  ASSERT_EQ(loaded.compare.count("metric"), 1u);
  EXPECT_EQ(loaded.compare.at("metric").values, std::vector<std::string>{"torque_diff_nm"});
  EXPECT_FALSE(loaded.compare.at("metric").is_list);
  EXPECT_EQ(loaded.compare.at("by").values, std::vector<std::string>{"load.mass_kg"});
  EXPECT_TRUE(loaded.compare.at("by").is_list);
}

TEST(ConfigSchemaTest, SweepValuesAreValidatedAndSetWins) {
  const ConfigError e = LoadError(Fixture("sweep.yaml"), {"sweep.load.mass_kg=[3, 80]"});
  ASSERT_EQ(e.issues.size(), 1u) << e.what();
  EXPECT_EQ(e.key, "load.mass_kg");
  EXPECT_NE(e.issues[0].message.find("[0, 50] kg, got 80"), std::string::npos);

  // A key given with --set leaves the sweep.
  const auto fixed = MakeSchema().Load(Fixture("sweep.yaml"), {"seed=9"});
  ASSERT_EQ(fixed.sweep.size(), 2u);
  EXPECT_EQ(fixed.sweep[1].name, "load.mass_kg=4.5");
  EXPECT_EQ(fixed.config.seed, 9);

  // List-valued sweeps get filesystem-safe names.
  const auto lists = MakeSchema().Load(Fixture("empty.yaml"), {"sweep.dqn.hidden=[[64, 64], [8]]"});
  ASSERT_EQ(lists.sweep.size(), 2u);
  EXPECT_EQ(lists.sweep[0].name, "dqn.hidden=64_64");
  EXPECT_EQ(lists.sweep[0].assignments[0].value, "[64, 64]");
}

TEST(ConfigSchemaTest, LongVariantNamesAreCutButStayDistinct) {
  const std::string stem(300, 'a');
  const std::string sweep = "sweep.note=[" + stem + "x, " + stem + "y, " + "\"a/b c\"]";
  const auto loaded = MakeSchema().LoadDefaults({sweep});
  ASSERT_EQ(loaded.sweep.size(), 3u);
  EXPECT_LE(loaded.sweep[0].name.size(), 160u);
  EXPECT_LE(loaded.sweep[1].name.size(), 160u);
  EXPECT_NE(loaded.sweep[0].name, loaded.sweep[1].name);
  EXPECT_EQ(loaded.sweep[2].name, "note=a_b_c");
  EXPECT_EQ(loaded.sweep[2].assignments[0].value, "\"a/b c\"");
  // The same grid gets the same names (a resumed sweep finds its folders).
  EXPECT_EQ(MakeSchema().LoadDefaults({sweep}).sweep[0].name, loaded.sweep[0].name);
}

TEST(ConfigSchemaTest, OversizedSweepIsRefused) {
  // 101 × 100 = 10100 variants, beyond the 10000 a sweep may have.
  std::string seeds = "sweep.seed=[0";
  for (int i = 1; i <= 100; ++i) seeds += "," + std::to_string(i);
  std::string lrs = "sweep.dqn.lr=[0.01";
  for (int i = 2; i <= 100; ++i) lrs += "," + std::to_string(i / 100.0);
  const ConfigError e = LoadError(Fixture("empty.yaml"), {seeds + "]", lrs + "]"});
  ASSERT_EQ(e.issues.size(), 1u);
  EXPECT_NE(e.issues[0].message.find("more than 10000 variants"), std::string::npos);
  // 101 × 99 fits.
  lrs = "sweep.dqn.lr=[0.02";
  for (int i = 3; i <= 100; ++i) lrs += "," + std::to_string(i / 100.0);
  EXPECT_EQ(MakeSchema().LoadDefaults({seeds + "]", lrs + "]"}).sweep.size(), 101u * 99u);
}

TEST(ConfigSchemaTest, ApplyAssignmentsValidatesAndLeavesRootOnError) {
  const auto s = MakeSchema();
  TestRoot root;
  EXPECT_THROW(s.ApplyAssignments(root, {{"dqn.lr", "0.5"}, {"load.mode", "glue"}}), ConfigError);
  EXPECT_TRUE(root == TestRoot{});
  // The validator sees the assignments together.
  EXPECT_THROW(s.ApplyAssignments(root, {{"dqn.replay_capacity", "4"}}), ConfigError);
  EXPECT_TRUE(root == TestRoot{});
  s.ApplyAssignments(root, {{"dqn.lr", "0.5"}});
  EXPECT_EQ(root.dqn.lr, 0.5);
}

TEST(ConfigSchemaTest, EmitThenReloadGivesTheSameConfig) {
  const auto s = MakeSchema();
  auto loaded = s.Load(Fixture("valid.yaml"));
  // Values that a lossy printer would change.
  loaded.config.dqn.lr = 0.1 + 0.2;
  loaded.config.load.mass_kg = 1.0 / 3.0;
  loaded.config.limb.link_length_m[2] = 1e-300;
  loaded.config.dqn.replay_capacity = std::numeric_limits<std::uint64_t>::max();
  loaded.config.seed = std::numeric_limits<std::int64_t>::max();
  loaded.config.levels_rad_s = {};
  loaded.config.limb.self_collide = false;
  const std::string text = s.Emit(loaded.config, loaded.name, "quotes \" and\nnewlines");

  const fs::path dir = TempFolder("round_trip");
  WriteFile(dir / "config.yaml", text);
  const auto again = s.Load((dir / "config.yaml").string());
  EXPECT_TRUE(again.config == loaded.config) << text;
  EXPECT_EQ(again.name, loaded.name);
  EXPECT_EQ(again.description, "quotes \" and\nnewlines");
  EXPECT_NE(text.find("dqn:\n  lr: 0.30000000000000004\n"), std::string::npos) << text;
  EXPECT_EQ(s.Emit(again.config, again.name, again.description), text);
}

TEST(ConfigSchemaTest, StringsThatLookLikeOtherTypesRoundTrip) {
  const auto s = MakeSchema();
  const fs::path dir = TempFolder("strings");
  for (const std::string note :
       {"yes", "null", "1e3", "a: b", "", "#x", "- y", "[z]", "plain_word"}) {
    TestRoot root;
    root.note = note;
    WriteFile(dir / "config.yaml", s.Emit(root));
    EXPECT_EQ(s.Load((dir / "config.yaml").string()).config.note, note);
  }
  // A plain word stays unquoted, so config.yaml reads naturally.
  EXPECT_NE(s.Emit(TestRoot{}).find("\nnote: plain\n"), std::string::npos);
}

TEST(ConfigSchemaTest, SweepVariantsAreValidatedTogether) {
  // Each value is fine alone, but a replay memory of 16 cannot hold a batch of 32.
  const ConfigError e = LoadError(Fixture("sweep.yaml"), {"sweep.dqn.replay_capacity=[16, 1000]"});
  ASSERT_EQ(e.issues.size(), 6u) << e.what();  // every variant with capacity 16: 2 masses × 3 seeds
  EXPECT_EQ(e.key, "dqn.replay_capacity");
  EXPECT_EQ(e.file, "--set");
  EXPECT_NE(
      std::string(e.what()).find("sweep variant 'load.mass_kg=3,seed=1,dqn.replay_capacity=16'"),
      std::string::npos)
      << e.what();
}

TEST(ConfigSchemaTest, KeyListingsShowEveryKey) {
  const auto s = MakeSchema();
  const auto keys = s.Keys();
  ASSERT_EQ(keys.size(), 14u);
  EXPECT_EQ(keys[1].key, "dqn.lr");
  EXPECT_EQ(keys[1].type, "number");
  EXPECT_EQ(keys[1].default_value, "0.001");
  EXPECT_EQ(keys[1].allowed, "(0, 1]");
  EXPECT_EQ(keys[6].allowed, "fused | force");
  EXPECT_EQ(keys[7].type, "list of 3 numbers");
  EXPECT_EQ(keys[7].default_value, "[0.2, 0.2, 0.08]");

  const std::string text = ListKeysText(keys);
  EXPECT_EQ(std::count(text.begin(), text.end(), '\n'), 15);  // header + one line per key
  // Columns are aligned: the doc column starts at the same offset on every line.
  std::istringstream lines(text);
  std::string header, line;
  std::getline(lines, header);
  const auto doc_column = header.find("doc");
  while (std::getline(lines, line)) {
    ASSERT_GT(line.size(), doc_column);
    EXPECT_NE(line[doc_column], ' ') << line;
    EXPECT_EQ(line[doc_column - 1], ' ') << line;
  }
  const std::string md = ListKeysMarkdown(keys);
  EXPECT_NE(md.find("### `dqn`"), std::string::npos);
  EXPECT_NE(md.find("| `load.mode` | string | `fused` |  | `fused \\| force` |"), std::string::npos)
      << md;
}

TEST(ConfigSchemaTest, EditDistanceAndSafeNames) {
  EXPECT_EQ(EditDistance("lr", "lr"), 0);
  EXPECT_EQ(EditDistance("lr", "rl"), 1);  // a transposition
  EXPECT_EQ(EditDistance("kitten", "sitting"), 3);
  EXPECT_EQ(EditDistance("", "abc"), 3);
  EXPECT_EQ(FilesystemSafe("run/../x y"), "run_.._x_y");
  EXPECT_EQ(FilesystemSafe(".hidden"), "_.hidden");
}

}  // namespace
}  // namespace app::schema
