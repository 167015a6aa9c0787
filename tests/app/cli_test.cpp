// The command line as a user meets it: help, version, exit codes, gaitlab pose, config errors.

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "sim2d/motor.h"

#include "tests/app/gaitlab_process.h"

namespace {

using gaitlab_test::Gaitlab;
using gaitlab_test::TempDir;
using gaitlab_test::WriteText;

TEST(Cli, HelpAndVersion) {
  const auto help = Gaitlab("--help");
  EXPECT_EQ(help.exit_code, 0);
  for (const char* cmd : {"run", "eval", "compare", "pose", "emulate", "real"}) {
    EXPECT_NE(help.out.find(cmd), std::string::npos) << cmd;
  }
  const auto version = Gaitlab("--version");
  EXPECT_EQ(version.exit_code, 0);
  EXPECT_NE(version.out.find("gaitlab "), std::string::npos);
}

TEST(Cli, UsageErrorsExitTwo) {
  EXPECT_EQ(Gaitlab("").exit_code, 2);
  EXPECT_EQ(Gaitlab("frobnicate").exit_code, 2);
  EXPECT_EQ(Gaitlab("pose").exit_code, 2);  // --q-deg is required
  const auto bad = Gaitlab("pose --q-deg 50,abc,30");
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("abc"), std::string::npos) << bad.err;
  EXPECT_EQ(Gaitlab("pose --q-deg 50,-90").exit_code, 2);
  EXPECT_EQ(Gaitlab("pose --q-deg 50,-90,30 --load-kg -1").exit_code, 2);
  EXPECT_EQ(Gaitlab("run experiments/does_not_exist.yaml").exit_code, 2);
}

TEST(Cli, PoseTorquesMatchStatics) {
  for (const char* load : {"0", "3", "7"}) {
    const auto r = Gaitlab(std::string("pose --q-deg 50,-90,30 --load-kg ") + load);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const auto j = nlohmann::json::parse(r.out);
    for (int i = 0; i < 3; ++i) {
      const double tau = j["torque_nm"][i];
      const double ref = j["analytic_torque_nm"][i];
      EXPECT_NEAR(tau, ref, std::max(0.02 * std::abs(ref), 0.05))
          << "joint " << i << " load " << load;
    }
    EXPECT_DOUBLE_EQ(j["load_kg"].get<double>(), std::stod(load));
    EXPECT_EQ(j["links"].size(), 3u);
    // The motors hold the pose up to their friction: a joint stops where the position gain's pull
    // no longer beats Coulomb friction, |Δq| ≤ coulomb / kp (the motor section's defaults).
    const sim2d::MotorConfig motor;
    const double asked[3] = {50.0, -90.0, 30.0};
    for (int i = 0; i < 3; ++i) {
      const double deadband = motor.coulomb_friction_nm[i] / motor.kp_nm_per_rad[i];
      EXPECT_NEAR(j["q_rad"][i].get<double>(), asked[i] * M_PI / 180.0, deadband + 1e-6)
          << "joint " << i << " load " << load;
    }
    // The endpoint by forward kinematics of the reported angles: hip + Σ L_i (sin θ_i, −cos θ_i).
    const double t1 = j["q_rad"][0].get<double>(), t2 = t1 + j["q_rad"][1].get<double>(),
                 t3 = t2 + j["q_rad"][2].get<double>();
    EXPECT_NEAR(j["endpoint_m"][0].get<double>(), 0.2 * sin(t1) + 0.2 * sin(t2) + 0.08 * sin(t3),
                1e-5);
    EXPECT_NEAR(j["endpoint_m"][1].get<double>(),
                0.4 - 0.2 * cos(t1) - 0.2 * cos(t2) - 0.08 * cos(t3), 1e-5);
  }
}

TEST(Cli, ConfigErrorsNameFileLineKeyAndWriteNothing) {
  const auto dir = TempDir("config_errors");
  WriteText(dir / "bad.yaml", "name: bad\nload:\n  mass_kg: 3\ndqn:\n  lrr: 0.001\n");
  const auto unknown =
      Gaitlab("run '" + (dir / "bad.yaml").string() + "' --out '" + (dir / "runs").string() + "'");
  EXPECT_EQ(unknown.exit_code, 2);
  EXPECT_NE(unknown.err.find("bad.yaml:5"), std::string::npos) << unknown.err;
  EXPECT_NE(unknown.err.find("dqn.lrr"), std::string::npos) << unknown.err;
  EXPECT_NE(unknown.err.find("did you mean 'dqn.lr'"), std::string::npos) << unknown.err;
  EXPECT_FALSE(std::filesystem::exists(dir / "runs")) << "nothing may be written for a bad file";

  WriteText(dir / "range.yaml", "load: {mass_kg: -2}\n");
  const auto range = Gaitlab("run '" + (dir / "range.yaml").string() + "' --out '" +
                             (dir / "runs").string() + "'");
  EXPECT_EQ(range.exit_code, 2);
  EXPECT_NE(range.err.find("load.mass_kg"), std::string::npos) << range.err;
  EXPECT_NE(range.err.find("[0, 50]"), std::string::npos) << range.err;

  WriteText(dir / "type.yaml", "train: {max_attempts: many}\n");
  const auto type =
      Gaitlab("run '" + (dir / "type.yaml").string() + "' --out '" + (dir / "runs").string() + "'");
  EXPECT_EQ(type.exit_code, 2);
  EXPECT_NE(type.err.find("train.max_attempts"), std::string::npos) << type.err;

  const auto set = Gaitlab("run experiments/quickstart.yaml --set dqn.gama=0.9 --out '" +
                           (dir / "runs").string() + "'");
  EXPECT_EQ(set.exit_code, 2);
  EXPECT_NE(set.err.find("dqn.gamma"), std::string::npos) << set.err;
  EXPECT_FALSE(std::filesystem::exists(dir / "runs"));
  std::filesystem::remove_all(dir);
}

TEST(Cli, DocsAreGeneratedFromTheKeyTable) {
  const auto r = Gaitlab("run --list-keys-markdown");
  ASSERT_EQ(r.exit_code, 0);
  EXPECT_EQ(r.out, gaitlab_test::Slurp(std::filesystem::path(GAITLAB_SOURCE_DIR) /
                                       "docs/experiment-files.md"))
      << "docs/experiment-files.md is stale: regenerate it with gaitlab run --list-keys-markdown";
  const auto text = Gaitlab("run --list-keys");
  EXPECT_NE(text.out.find("dqn.lr"), std::string::npos);
  EXPECT_NE(text.out.find("load.mass_kg"), std::string::npos);
}

TEST(Cli, NoQtInTheBinary) {
  const int status = std::system("ldd '" GAITLAB_BIN "' | grep -qi qt");
  EXPECT_NE(WEXITSTATUS(status), 0) << "gaitlab links a Qt library (through OpenCV's GUI module?)";
}

}  // namespace
