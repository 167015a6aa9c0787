// `--live` end to end, over HTTP on 127.0.0.1: a short real training run answers its endpoints,
// streams an event per attempt while it trains, refuses a POST without the page's token and a
// foreign Host, and stops on its STOP; the real limb's page shows its signals and its STOP gives
// the emulated motors the stop frames; STEP releases exactly one control step; bad flags are
// usage errors; without --live nothing listens.

#include <chrono>
#include <csignal>
#include <filesystem>
#include <string>

#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <nlohmann/json.hpp>
#include <sys/socket.h>
#include <unistd.h>

#include "tests/app/gaitlab_process.h"
#include "tests/app/live_client.h"
#include "tests/app/real_rig.h"
#include "tests/hw/stop_frames.h"

namespace {

namespace fs = std::filesystem;
using gaitlab_test::Background;
using gaitlab_test::GetJson;
using gaitlab_test::Slurp;
using gaitlab_test::TempDir;
using gaitlab_test::WaitUntil;
using nlohmann::json;

const fs::path kReference = fs::path(GAITLAB_SOURCE_DIR) / "assets/reference_run";

// Trains until stopped (the STOP button or SIGINT); the wall-clock bound only keeps a broken build
// from running on.
constexpr const char* kLongRun =
    " --set train.max_attempts=100000 --set train.max_wall_s=120 --set train.eval_every_attempts=6";

/// `gaitlab run tiny.yaml --live 0 …` in the background, in its own folder.
struct LiveRun {
  explicit LiveRun(const std::string& name, const std::string& flags = "") : dir(TempDir(name)) {
    gaitlab_test::WriteText(dir / "tiny.yaml", gaitlab_test::kTinyExperiment);
    process = std::make_unique<Background>(
        "run tiny.yaml --out runs --live 0" + std::string(kLongRun) + " " + flags, dir, dir / "out",
        dir / "err");
    port = gaitlab_test::WaitForLivePort(dir / "err", *process);
  }
  ~LiveRun() {
    process.reset();
    fs::remove_all(dir);
  }
  std::string Err() const { return Slurp(dir / "err"); }

  fs::path dir;
  std::unique_ptr<Background> process;
  int port = 0;
};

httplib::Headers Token(const std::string& token) {
  return {{"X-Gaitlab-Token", token}};
}

TEST(Live, TrainingRunServesItsPageDataAndEventsAndStopsOnItsButton) {
  LiveRun run("live_train");
  ASSERT_GT(run.port, 0) << run.Err();
  auto client = gaitlab_test::LiveClient(run.port);

  // The page: from the binary, with its token, loading nothing from anywhere else.
  const httplib::Result page = client->Get("/");
  ASSERT_TRUE(page) << httplib::to_string(page.error());
  EXPECT_EQ(page->status, 200);
  EXPECT_NE(page->get_header_value("Content-Type").find("text/html"), std::string::npos);
  const std::string token = gaitlab_test::PageToken(page->body);
  EXPECT_EQ(token.size(), 32u) << page->body.substr(0, 400);
  EXPECT_EQ(page->body.find("http://"), std::string::npos)
      << "the page loads nothing from elsewhere";
  EXPECT_EQ(page->body.find("https://"), std::string::npos);
  EXPECT_NE(page->get_header_value("Content-Security-Policy").find("default-src 'none'"),
            std::string::npos);
  EXPECT_EQ(page->get_header_value("X-Frame-Options"), "DENY");

  const json status = GetJson(*client, "/api/status");
  EXPECT_EQ(status["mode"], "train");
  EXPECT_EQ(status["name"], "tiny");
  EXPECT_EQ(status["state"], "training");
  EXPECT_EQ(status["stop"], true);
  EXPECT_EQ(status["step"], false);

  // The event stream: the hello and the state, then one event per attempt as it ends, numbered
  // 1, 2, 3, …, and the greedy evaluations (every 6 attempts) while the run is still training.
  int attempts = 0, evals = 0;
  bool hello = false, training = false;
  ASSERT_TRUE(gaitlab_test::ReadEvents(*client, [&](const gaitlab_test::LiveEvent& e) {
    if (e.name == "hello") hello = e.data["mode"] == "train";
    if (e.name == "status") training = e.data["state"] == "training";
    if (e.name == "attempt") {
      EXPECT_EQ(e.data["attempt"], attempts + 1);
      for (const char* key : {"steps", "total_steps", "completed", "return", "epsilon", "loss"}) {
        EXPECT_TRUE(e.data.contains(key)) << key;
      }
      ++attempts;
    }
    if (e.name == "eval") {
      EXPECT_EQ(e.data["attempt"].get<int>() % 6, 0);
      EXPECT_GE(e.data["tracking_rms_mm"].get<double>(), 0.0);
      ++evals;
    }
    return attempts < 13 || evals < 2;
  }));
  EXPECT_TRUE(hello);
  EXPECT_TRUE(training);
  EXPECT_TRUE(run.process->running()) << "the rows came while it trained\n" << run.Err();

  const json rows = GetJson(*client, "/api/attempts?since=3");
  ASSERT_TRUE(rows.is_array());
  ASSERT_FALSE(rows.empty());
  EXPECT_EQ(rows[0]["attempt"], 4);
  EXPECT_GE(GetJson(*client, "/api/evals").size(), 2u);

  // The frame: the rollout video's drawing as JPEG, once the page asked for frames.
  int frame_status = 0;
  std::string jpeg, frame_type;
  ASSERT_TRUE(WaitUntil([&] {
    const httplib::Result frame = client->Get("/frame.jpg");
    frame_status = frame ? frame->status : -1;
    if (frame) {
      jpeg = frame->body;
      frame_type = frame->get_header_value("Content-Type");
    }
    return frame_status == 200;
  })) << frame_status
      << " " << jpeg;
  EXPECT_EQ(frame_type, "image/jpeg");
  ASSERT_GT(jpeg.size(), 1000u);
  EXPECT_EQ(static_cast<unsigned char>(jpeg[0]), 0xFF);
  EXPECT_EQ(static_cast<unsigned char>(jpeg[1]), 0xD8);

  // A page of another site whose name resolves here (DNS rebinding) is refused.
  const httplib::Result foreign = client->Get("/api/status", {{"Host", "attacker.example:80"}});
  ASSERT_TRUE(foreign);
  EXPECT_EQ(foreign->status, 403);

  // Buttons without the page's token are refused, and the run goes on.
  for (const httplib::Headers& headers : {httplib::Headers{}, Token("0123456789abcdef")}) {
    const httplib::Result refused = client->Post("/api/stop", headers, "", "text/plain");
    ASSERT_TRUE(refused);
    EXPECT_EQ(refused->status, 403);
  }
  const int before = GetJson(*client, "/api/status")["attempts"];
  ASSERT_TRUE(WaitUntil([&] { return GetJson(*client, "/api/status")["attempts"] > before + 2; }))
      << "training goes on after a refused STOP";
  const httplib::Result step = client->Post("/api/step", Token(token), "", "text/plain");
  ASSERT_TRUE(step);
  EXPECT_EQ(step->status, 409) << "STEP is for gaitlab real --step";

  // STOP with the token: the same stop as SIGINT, after the attempt, with last.ckpt written.
  const httplib::Result stop = client->Post("/api/stop", Token(token), "", "text/plain");
  ASSERT_TRUE(stop);
  EXPECT_EQ(stop->status, 200);
  EXPECT_EQ(run.process->Wait(), 1) << run.Err();
  EXPECT_NE(run.Err().find("[info] live page: STOP pressed"), std::string::npos) << run.Err();
  EXPECT_NE(run.Err().find("interrupted after attempt"), std::string::npos) << run.Err();
  EXPECT_TRUE(fs::exists(run.dir / "runs/tiny/last.ckpt"));
  EXPECT_NE(Slurp(run.dir / "runs/tiny/log.txt").find("live: http://127.0.0.1:"),
            std::string::npos);
  EXPECT_FALSE(client->Get("/api/status")) << "the server ends with the run";
}

TEST(Live, WithoutLiveNothingListens) {
  const fs::path dir = TempDir("live_none");
  gaitlab_test::WriteText(dir / "tiny.yaml", gaitlab_test::kTinyExperiment);
  Background run("run tiny.yaml --out runs" + std::string(kLongRun), dir, dir / "out", dir / "err");
  // Training has begun (its stop handlers are in place) once the first checkpoint is written.
  ASSERT_TRUE(WaitUntil([&] { return fs::exists(dir / "runs/tiny/train.csv") || !run.running(); }));
  ASSERT_TRUE(run.running()) << Slurp(dir / "err");
  // No socket among the process's descriptors.
  int sockets = 0;
  for (const auto& fd : fs::directory_iterator("/proc/" + std::to_string(run.pid()) + "/fd")) {
    std::error_code ec;
    if (fs::read_symlink(fd.path(), ec).string().rfind("socket:", 0) == 0) ++sockets;
  }
  EXPECT_EQ(sockets, 0);
  run.Signal(SIGINT);
  EXPECT_EQ(run.Wait(), 1);
  EXPECT_EQ(Slurp(dir / "err").find("live:"), std::string::npos);
  fs::remove_all(dir);
}

TEST(Live, BadFlagsAreUsageErrorsAndAPortInUseIsNamed) {
  const fs::path dir = TempDir("live_flags");
  gaitlab_test::WriteText(dir / "tiny.yaml", gaitlab_test::kTinyExperiment);
  struct Case {
    std::string args, message;
  };
  const Case cases[] = {
      {"run tiny.yaml --live abc", "--live: expected a port number 0-65535"},
      {"run tiny.yaml --live 70000", "--live: expected a port number 0-65535"},
      {"run tiny.yaml --live --live-bind 1.2.3", "--live-bind: expected a numeric IPv4 address"},
      {"run tiny.yaml --live-bind 127.0.0.1", "--live-bind: needs --live"},
      {"eval run --live x", "--live: expected a port number"},
  };
  fs::copy(kReference, dir / "run", fs::copy_options::recursive);
  for (const Case& c : cases) {
    const auto r =
        gaitlab_test::Gaitlab(c.args + (c.args.rfind("run", 0) == 0 ? " --out runs" : ""), dir);
    EXPECT_EQ(r.exit_code, 2) << c.args << "\n" << r.err;
    EXPECT_NE(r.err.find(c.message), std::string::npos) << c.args << "\n" << r.err;
  }
  // A sweep is many runs: one page cannot show them.
  gaitlab_test::WriteText(dir / "sweep.yaml",
                          std::string(gaitlab_test::kTinyExperiment) + "sweep:\n  seed: [1, 2]\n");
  const auto sweep = gaitlab_test::Gaitlab("run sweep.yaml --out runs --live", dir);
  EXPECT_EQ(sweep.exit_code, 2) << sweep.err;
  EXPECT_NE(sweep.err.find("--live watches one run, not a sweep"), std::string::npos) << sweep.err;
  EXPECT_FALSE(fs::exists(dir / "runs")) << "nothing is written";
  EXPECT_FALSE(fs::exists(dir / "run/log.txt")) << "eval wrote nothing";

  // A port that another server listens on is named, nothing is written, and exit 1 (the world's
  // state, not the command line). Two servers never share a port (no SO_REUSEPORT).
  const int holder = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in address{};
  address.sin_family = AF_INET;
  address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  socklen_t length = sizeof address;
  ASSERT_EQ(::bind(holder, reinterpret_cast<sockaddr*>(&address), sizeof address), 0);
  ASSERT_EQ(::listen(holder, 1), 0);
  ASSERT_EQ(::getsockname(holder, reinterpret_cast<sockaddr*>(&address), &length), 0);
  const int port = ntohs(address.sin_port);
  const auto taken =
      gaitlab_test::Gaitlab("run tiny.yaml --out runs --live " + std::to_string(port), dir);
  ::close(holder);
  EXPECT_EQ(taken.exit_code, 1) << taken.err;
  EXPECT_NE(taken.err.find("cannot listen on 127.0.0.1:" + std::to_string(port)), std::string::npos)
      << taken.err;
  EXPECT_FALSE(fs::exists(dir / "runs"));
  fs::remove_all(dir);
}

// These tests are about the page, not the limb's timing: a loaded test machine (ctest -j2) must
// not stop the limb for stale feedback or a late step before the test presses STOP.
constexpr const char* kPatientLimb = "--set real.stale_periods=20 --set real.drive_watchdog_s=0.5 ";

/// A copy of the reference run, an emulator with its own page, and the limb's process.
struct LimbRig {
  explicit LimbRig(const std::string& name, const std::string& real_flags) : dir(TempDir(name)) {
    fs::copy(kReference, dir / "run", fs::copy_options::recursive);
    emulator = gaitlab_test::StartEmulator(kReference / "config.yaml", dir, "--live 0",
                                           dir / "emulator.log");
    real = std::make_unique<Background>("real run --bus " + emulator.LimbBus() +
                                            " --set output.figures=false --live 0 " + kPatientLimb +
                                            real_flags,
                                        dir, dir / "real.out", dir / "real.err");
    real_port = gaitlab_test::WaitForLivePort(dir / "real.err", *real);
    emulator_port = gaitlab_test::WaitForLivePort(emulator.err, *emulator.process);
  }
  ~LimbRig() {
    real.reset();
    emulator.process.reset();
    fs::remove_all(dir);
  }
  std::string RealErr() const { return Slurp(dir / "real.err"); }

  fs::path dir;
  gaitlab_test::Emulator emulator;
  std::unique_ptr<Background> real;
  int real_port = 0, emulator_port = 0;
};

TEST(Live, RealLimbPageShowsItsSignalsAndItsStopGivesTheMotorsTheStopFrames) {
  LimbRig rig("live_real", "--cycles 50");
  ASSERT_GT(rig.real_port, 0) << rig.RealErr();
  ASSERT_GT(rig.emulator_port, 0) << Slurp(rig.emulator.err);
  auto limb = gaitlab_test::LiveClient(rig.real_port);
  auto motors = gaitlab_test::LiveClient(rig.emulator_port);
  const std::string token = gaitlab_test::PageToken(limb->Get("/")->body);

  // Samples stream while the policy drives the limb: command and measurement per joint, the
  // step's jitter and latency, the safety state.
  json sample;
  ASSERT_TRUE(gaitlab_test::ReadEvents(*limb, [&](const gaitlab_test::LiveEvent& e) {
    if (e.name == "samples" && !e.data.empty()) sample = e.data.back();
    return sample.is_null() || sample["seq"].get<int>() < 50;
  })) << rig.RealErr();
  ASSERT_FALSE(sample.is_null());
  for (const char* key : {"omega_cmd_rad_s", "omega_rad_s", "q_cmd_rad", "q_rad", "tau_nm"}) {
    ASSERT_EQ(sample[key].size(), 3u) << key;
  }
  EXPECT_GE(sample["jitter_ms"].get<double>(), 0.0);
  EXPECT_GT(sample["latency_ms"].get<double>(), 0.0);
  EXPECT_EQ(sample["motor_mode"], json({true, true, true}));
  EXPECT_EQ(GetJson(*limb, "/api/status")["mode"], "real");
  // The emulator's page sees the same commands arrive, joint side, and the motors in motor mode.
  const json motor_status = GetJson(*motors, "/api/status");
  EXPECT_EQ(motor_status["mode"], "emulate");
  EXPECT_EQ(motor_status["state"], "motor mode") << motor_status.dump();
  const json seen = GetJson(*motors, "/api/samples?since=0");
  ASSERT_FALSE(seen.empty());
  EXPECT_EQ(seen.back()["motor_mode"], json({true, true, true}));
  EXPECT_GT(seen.back()["latency_ms"].get<double>(), 0.0);

  // STOP without the token: refused, and the limb runs on (more frames on the wire).
  const fs::path wire = rig.dir / "run/real/can.log";
  ASSERT_EQ(limb->Post("/api/stop", "", "text/plain")->status, 403);
  const std::size_t frames = gaitlab_test::MotorFrames(wire).size();
  ASSERT_TRUE(WaitUntil([&] { return gaitlab_test::MotorFrames(wire).size() > frames + 30; }));
  ASSERT_TRUE(rig.real->running()) << rig.RealErr();

  // STOP with it: the stop SIGINT gives, zero velocity then exit motor mode at every motor; asked
  // for, it is a normal end (info, exit 3), not a failure.
  ASSERT_EQ(limb->Post("/api/stop", Token(token), "", "text/plain")->status, 200);
  EXPECT_EQ(rig.real->Wait(), 3) << rig.RealErr();
  EXPECT_NE(rig.RealErr().find("stopped on request: limb stopped (stop request)"),
            std::string::npos)
      << rig.RealErr();
  EXPECT_EQ(rig.RealErr().find("error:"), std::string::npos) << rig.RealErr();
  // The server's own line of it is information too, not a warning (#24).
  EXPECT_NE(rig.RealErr().find("[info] live page: STOP pressed"), std::string::npos)
      << rig.RealErr();
  EXPECT_EQ(rig.RealErr().find("[warning]"), std::string::npos) << rig.RealErr();
  EXPECT_EQ(json::parse(Slurp(rig.dir / "run/real/summary.json"))["stopped"]["cause"],
            "stop request");
  // The emulator's page saw the motors leave motor mode and go limp.
  ASSERT_TRUE(WaitUntil([&] {
    const json s = GetJson(*motors, "/api/status");
    return s["state"] == "limp" &&
           s["detail"].get<std::string>().find("in motor mode") == std::string::npos;
  })) << GetJson(*motors, "/api/status").dump();
  EXPECT_EQ(rig.emulator.Stop(), 0);
  hw::testing::ExpectZeroVelocityThenExit(gaitlab_test::MotorFrames(rig.dir / "emulator.log"));
}

TEST(Live, StepButtonReleasesExactlyOneControlStep) {
  LimbRig rig("live_step", "--step --cycles 1");
  ASSERT_GT(rig.real_port, 0) << rig.RealErr();
  auto limb = gaitlab_test::LiveClient(rig.real_port);
  const std::string token = gaitlab_test::PageToken(limb->Get("/")->body);
  auto waiting = [&] {
    const json s = GetJson(*limb, "/api/status");
    return s["state"] == "waiting for STEP" ? s["samples"].get<int>() : -1;
  };
  // Homed, the limb holds before its first step: no sample yet.
  ASSERT_TRUE(WaitUntil([&] { return waiting() == 0; })) << rig.RealErr();
  EXPECT_EQ(GetJson(*limb, "/api/status")["step"], true);
  ASSERT_EQ(limb->Post("/api/step", "", "text/plain")->status, 403);
  // Each press: one step, then it holds again.
  for (int press = 1; press <= 3; ++press) {
    ASSERT_EQ(limb->Post("/api/step", Token(token), "", "text/plain")->status, 200);
    ASSERT_TRUE(WaitUntil([&] { return waiting() == press; }))
        << "press " << press << ": " << GetJson(*limb, "/api/status").dump();
  }
  EXPECT_EQ(waiting(), 3);
  // STOP asked for: a normal end, exit 3.
  ASSERT_EQ(limb->Post("/api/stop", Token(token), "", "text/plain")->status, 200);
  EXPECT_EQ(rig.real->Wait(), 3) << rig.RealErr();
  EXPECT_EQ(rig.emulator.Stop(), 0);
  hw::testing::ExpectZeroVelocityThenExit(gaitlab_test::MotorFrames(rig.dir / "emulator.log"));
}

}  // namespace
