// `gaitlab view` over HTTP: it listens on 127.0.0.1 only, serves no file outside the folders it
// was given (`..`, encoded or not, absolute paths, symlinks out, other roots), refuses a foreign
// Host, reads a run being written anew on each request, computes the logged cycles' tracking
// error as docs/design.md §5 defines it, shows a --live page's run beside them (asking that port
// only), and exits 2 with a clear message for a RUNS_DIR that does not exist or holds no run. The
// run folders here are written by hand (the browser test trains real ones): each file as
// docs/run-folder.md describes it.

#include <cmath>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>

#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <ifaddrs.h>
#include <netinet/in.h>
#include <nlohmann/json.hpp>
#include <sys/socket.h>
#include <unistd.h>

#include "tests/app/gaitlab_process.h"
#include "tests/app/live_client.h"
#include "tests/app/real_rig.h"

namespace {

namespace fs = std::filesystem;
using gaitlab_test::Background;
using gaitlab_test::Slurp;
using gaitlab_test::WaitUntil;
using gaitlab_test::WriteText;
using nlohmann::json;

constexpr const char* kSecret = "the-secret-outside-the-runs";

// train.csv with `rows` attempts (the columns the page draws).
std::string TrainCsv(int rows) {
  std::string csv = "attempt,steps,total_steps,completed,fail_cause,return,epsilon,loss\n";
  for (int a = 1; a <= rows; ++a) {
    csv += std::to_string(a) + ",100," + std::to_string(100 * a) + ",0,timeout," +
           std::to_string(-10 + a) + ",0.5," + (a == 1 ? "nan" : "0.25") + "\n";
  }
  return csv;
}

// A run folder as gaitlab writes it, without the checkpoints.
void WriteRun(const fs::path& run, int rows, bool finished) {
  fs::create_directories(run / "figures");
  WriteText(run / "config.yaml", "name: \"hand\"\nseed: 3\ntrain:\n  max_attempts: 12\n");
  WriteText(run / "train.csv", TrainCsv(rows));
  WriteText(run / "figures/trajectory.png", "not really a PNG");
  if (finished) WriteText(run / "summary.json", R"({"tracking_rms_mm": 1.5, "seed": 3})");
}

// `gaitlab view ARGS` in `dir`, its URL read from its stdout.
struct View {
  View(const std::string& args, const fs::path& dir)
      : process("view " + args, dir, dir / "view.out", dir / "view.err") {
    const std::regex line(R"(^http://127\.0\.0\.1:([0-9]+)/\n)");
    WaitUntil([&] {
      std::smatch m;
      const std::string text = Slurp(dir / "view.out");
      if (std::regex_search(text, m, line)) port = std::stoi(m[1]);
      return port != 0 || !process.running();
    });
  }
  ~View() {
    process.Signal(SIGINT);
    process.Wait();
  }
  Background process;
  int port = 0;
};

httplib::Result Get(httplib::Client& client, const std::string& path) {
  return client.Get(path.c_str());
}

TEST(View, ServesNoFileOutsideTheFoldersItWasGiven) {
  const fs::path dir = gaitlab_test::TempDir("view_paths");
  WriteRun(dir / "runs/a", 3, true);
  // Outside the runs: a secret, a run folder of its own, and ways into both from inside.
  WriteText(dir / "secret.json", std::string("{\"s\": \"") + kSecret + "\"}");
  WriteText(dir / "secret.png", kSecret);
  WriteRun(dir / "elsewhere", 2, true);
  WriteText(dir / "elsewhere/secret.json", std::string("{\"s\": \"") + kSecret + "\"}");
  fs::create_symlink(dir / "secret.json", dir / "runs/a/leak.json");
  fs::create_symlink(dir / "secret.png", dir / "runs/a/figures/leak.png");
  fs::create_directory_symlink(dir / "elsewhere", dir / "runs/a/out");
  fs::create_directory_symlink(dir / "elsewhere", dir / "runs/b");  // a run folder behind a link
  WriteText(dir / "runs/a/last.ckpt", kSecret);                     // not a file the view serves

  View view("runs --port 0", dir);
  ASSERT_GT(view.port, 0) << Slurp(dir / "view.err");
  auto client = gaitlab_test::LiveClient(view.port);

  // What it may serve.
  const json runs = gaitlab_test::GetJson(*client, "/api/runs");
  ASSERT_EQ(runs["runs"].size(), 1u) << runs.dump();  // runs/b lies outside: not listed
  EXPECT_EQ(runs["runs"][0]["id"], "0/a");
  EXPECT_EQ(runs["runs"][0]["figures"], json::array({"trajectory.png"})) << runs.dump();
  EXPECT_EQ(runs["runs"][0].dump().find(kSecret), std::string::npos);
  const httplib::Result figure = Get(*client, "/files/0/a/figures/trajectory.png");
  ASSERT_TRUE(figure);
  EXPECT_EQ(figure->status, 200);
  EXPECT_EQ(figure->body, "not really a PNG");
  EXPECT_EQ(figure->get_header_value("Content-Type"), "image/png");
  EXPECT_EQ(Get(*client, "/files/0/a/summary.json")->status, 200);
  EXPECT_EQ(Get(*client, "/files/0/a/figures/missing.png")->status, 404);

  // What it must not: every way out, and files of the runs it does not serve.
  const std::string absolute = (dir / "secret.json").string();
  for (const std::string& path : std::vector<std::string>{"/files/0/../secret.json",
                                                          "/files/0/a/../../secret.json",
                                                          "/files/0/%2e%2e/secret.json",
                                                          "/files/0/a/%2E%2E/%2e%2e/secret.json",
                                                          "/files/0/a/..%2f..%2fsecret.json",
                                                          "/files/" + absolute,
                                                          "/files/0/" + absolute,
                                                          "/files/0//" + absolute,
                                                          "/files/0/a/./../../secret.json",
                                                          "/files/0/a/leak.json",
                                                          "/files/0/a/figures/leak.png",
                                                          "/files/0/a/out/secret.json",
                                                          "/files/0/b/secret.json",
                                                          "/files/1/secret.json",
                                                          "/files/-1/secret.json",
                                                          "/files/0/a/last.ckpt",
                                                          "/api/train?run=0/a/out",
                                                          "/api/train?run=0/..%2felsewhere",
                                                          "/api/train?run=0/b",
                                                          "/api/train?run=" + absolute,
                                                          "/api/eval?run=0/a/out"}) {
    const httplib::Result r = Get(*client, path);
    ASSERT_TRUE(r) << path;
    EXPECT_TRUE(r->status == 403 || r->status == 404) << path << ": " << r->status;
    EXPECT_EQ(r->body.find(kSecret), std::string::npos) << path;
    EXPECT_EQ(r->body.find("\"s\""), std::string::npos) << path;
  }
  // The traversals are refused as such, not merely not found.
  EXPECT_EQ(Get(*client, "/files/0/a/../../secret.json")->status, 403);
  EXPECT_EQ(Get(*client, "/files/0/a/leak.json")->status, 403);
  EXPECT_EQ(Get(*client, "/files/0/a/out/secret.json")->status, 403);
  fs::remove_all(dir);
}

// The local addresses of the sockets listening on `port` in `table` (/proc/net/tcp or tcp6), hex
// as the kernel writes them (0100007F is 127.0.0.1).
std::vector<std::string> ListeningAddresses(const char* table, int port) {
  std::istringstream in(Slurp(table));
  std::vector<std::string> addresses;
  char hex_port[8];
  std::snprintf(hex_port, sizeof hex_port, "%04X", port);
  for (std::string line; std::getline(in, line);) {
    std::istringstream fields(line);
    std::string slot, local, remote, state;
    fields >> slot >> local >> remote >> state;
    const std::size_t colon = local.find(':');
    if (state == "0A" && colon != std::string::npos && local.substr(colon + 1) == hex_port) {
      addresses.push_back(local.substr(0, colon));  // 0A: LISTEN
    }
  }
  return addresses;
}

TEST(View, ListensOnLoopbackOnlyAndAnswersToItsOwnNameOnly) {
  const fs::path dir = gaitlab_test::TempDir("view_loopback");
  WriteRun(dir / "runs/a", 3, true);
  View view("runs --port 0", dir);
  ASSERT_GT(view.port, 0) << Slurp(dir / "view.err");

  EXPECT_EQ(ListeningAddresses("/proc/net/tcp", view.port), std::vector<std::string>{"0100007F"});
  EXPECT_TRUE(ListeningAddresses("/proc/net/tcp6", view.port).empty());
  // Every other IPv4 address of this machine refuses the connection.
  ifaddrs* interfaces = nullptr;
  ASSERT_EQ(::getifaddrs(&interfaces), 0);
  for (ifaddrs* i = interfaces; i != nullptr; i = i->ifa_next) {
    if (i->ifa_addr == nullptr || i->ifa_addr->sa_family != AF_INET) continue;
    sockaddr_in address = *reinterpret_cast<const sockaddr_in*>(i->ifa_addr);
    if ((ntohl(address.sin_addr.s_addr) >> 24) == 127) continue;
    address.sin_port = htons(static_cast<std::uint16_t>(view.port));
    const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
    EXPECT_NE(::connect(fd, reinterpret_cast<const sockaddr*>(&address), sizeof address), 0)
        << i->ifa_name;
    ::close(fd);
  }
  ::freeifaddrs(interfaces);

  // DNS rebinding: a page of another site whose name resolves here is refused.
  auto client = gaitlab_test::LiveClient(view.port);
  const httplib::Result foreign =
      client->Get("/api/runs", {{"Host", "rebind.example:" + std::to_string(view.port)}});
  ASSERT_TRUE(foreign);
  EXPECT_EQ(foreign->status, 403);
  const httplib::Result page = client->Get("/");
  ASSERT_TRUE(page);
  EXPECT_EQ(page->status, 200);
  EXPECT_NE(page->body.find("gaitlab view"), std::string::npos);
  EXPECT_NE(page->body.find("function drawChart"), std::string::npos);  // charts.js, put in
  EXPECT_NE(page->get_header_value("Content-Security-Policy").find("default-src 'none'"),
            std::string::npos);
  fs::remove_all(dir);
}

TEST(View, ReadsARunBeingWrittenAnewOnEachRequestAndItsCyclesAsDefined) {
  const fs::path dir = gaitlab_test::TempDir("view_growing");
  const fs::path run = dir / "runs/sweep/seed=1";
  WriteRun(run, 2, false);
  // Two logged cycles: path errors of 1 and 2 mm, then 3 mm throughout; the first completes.
  WriteText(run / "eval.csv",
            "cycle,step,t_s,path_err_m,done,fail_cause\n"
            "0,0,0.01,0.001,0,none\n0,1,0.02,0.002,1,none\n"
            "1,0,0.03,0.003,0,none\n1,1,0.04,0.003,1,timeout\n");
  View view("runs --port 0", dir);
  ASSERT_GT(view.port, 0) << Slurp(dir / "view.err");
  auto client = gaitlab_test::LiveClient(view.port);

  json runs = gaitlab_test::GetJson(*client, "/api/runs");
  ASSERT_EQ(runs["runs"].size(), 1u);
  EXPECT_EQ(runs["runs"][0]["id"], "0/sweep/seed=1");
  EXPECT_EQ(runs["runs"][0]["name"], "runs/sweep/seed=1");
  EXPECT_FALSE(runs["runs"][0]["finished"]);
  EXPECT_EQ(runs["runs"][0]["config"]["train.max_attempts"], "12");
  json train = gaitlab_test::GetJson(*client, "/api/train?run=0/sweep/seed%3D1");
  EXPECT_EQ(train["rows"], 2);
  EXPECT_EQ(train["columns"]["return"], json::array({-9.0, -8.0}));
  EXPECT_EQ(train["columns"]["loss"], json::array({nullptr, 0.25}));  // nan
  EXPECT_EQ(train["columns"]["fail_cause"], json::array({"timeout", "timeout"}));

  const json eval = gaitlab_test::GetJson(*client, "/api/eval?run=0/sweep/seed%3D1");
  ASSERT_EQ(eval["cycles"].size(), 2u) << eval.dump();
  EXPECT_NEAR(eval["cycles"][0]["tracking_rms_mm"].get<double>(), std::sqrt((1.0 + 4.0) / 2), 1e-9);
  EXPECT_NEAR(eval["cycles"][0]["tracking_max_mm"].get<double>(), 2.0, 1e-9);
  EXPECT_NEAR(eval["cycles"][1]["tracking_rms_mm"].get<double>(), 3.0, 1e-9);
  EXPECT_TRUE(eval["cycles"][0]["completed"]);
  EXPECT_FALSE(eval["cycles"][1]["completed"]);
  EXPECT_EQ(eval["path_err_mm"].size(), 4u);

  // The run goes on: a checkpoint rewrites train.csv, then the run ends with summary.json, and a
  // second run appears beside it.
  WriteText(run / "train.csv", TrainCsv(5));
  train = gaitlab_test::GetJson(*client, "/api/train?run=0/sweep/seed%3D1");
  EXPECT_EQ(train["rows"], 5);
  WriteText(run / "summary.json", R"({"tracking_rms_mm": 1.25})");
  WriteRun(dir / "runs/sweep/seed=2", 1, false);
  runs = gaitlab_test::GetJson(*client, "/api/runs");
  ASSERT_EQ(runs["runs"].size(), 2u);
  EXPECT_TRUE(runs["runs"][0]["finished"]);
  EXPECT_EQ(runs["runs"][0]["summary"]["tracking_rms_mm"], 1.25);
  EXPECT_EQ(runs["runs"][1]["id"], "0/sweep/seed=2");
  fs::remove_all(dir);
}

TEST(View, ALivePageItWasGivenAppearsBesideTheFoldersRunsAndNoOtherPortIsAsked) {
  const fs::path dir = gaitlab_test::TempDir("view_live");
  WriteRun(dir / "runs/a", 3, true);
  WriteText(dir / "tiny.yaml", gaitlab_test::kTinyExperiment);
  Background run(
      "run tiny.yaml --out training --live 0 --set train.max_attempts=100000 "
      "--set train.max_wall_s=120",
      dir, dir / "run.out", dir / "run.err");
  const int live_port = gaitlab_test::WaitForLivePort(dir / "run.err", run);
  ASSERT_GT(live_port, 0) << Slurp(dir / "run.err");
  const std::string live = std::to_string(live_port);
  View view("runs --port 0 --live-port " + live, dir);
  ASSERT_GT(view.port, 0) << Slurp(dir / "view.err");
  auto client = gaitlab_test::LiveClient(view.port);

  const json runs = gaitlab_test::GetJson(*client, "/api/runs");
  ASSERT_EQ(runs["runs"].size(), 2u) << runs.dump();
  EXPECT_EQ(runs["runs"][1]["id"], "live/" + live);
  EXPECT_EQ(runs["runs"][1]["name"], "tiny (live :" + live + ")");
  EXPECT_TRUE(runs["runs"][1]["answering"]);
  // Its attempts as the live page serves them, and more of them later.
  json attempts;
  ASSERT_TRUE(WaitUntil([&] {
    attempts = gaitlab_test::GetJson(*client, "/api/live?port=" + live + "&what=attempts");
    return attempts.is_array() && attempts.size() >= 3;
  }));
  EXPECT_EQ(attempts[0]["attempt"], 1);
  EXPECT_TRUE(attempts[0].contains("return"));
  // Only the port it was given, only the endpoints it draws.
  EXPECT_EQ(client->Get(("/api/live?port=" + std::to_string(view.port) + "&what=attempts").c_str())
                ->status,
            403);
  EXPECT_EQ(client->Get(("/api/live?port=" + live + "&what=stop").c_str())->status, 403);
  EXPECT_EQ(client->Get(("/api/live?port=" + live + "&what=..%2fframe.jpg").c_str())->status, 403);
  EXPECT_EQ(client->Get("/api/live?port=x&what=attempts")->status, 400);

  run.Signal(SIGINT);
  EXPECT_EQ(run.Wait(), 1) << Slurp(dir / "run.err");
  // A page that went away: still listed, as not answering.
  const json after = gaitlab_test::GetJson(*client, "/api/runs");
  EXPECT_FALSE(after["runs"][1]["answering"]);
  EXPECT_EQ(client->Get(("/api/live?port=" + live + "&what=attempts").c_str())->status, 502);
  fs::remove_all(dir);
}

TEST(View, ARunsDirThatDoesNotExistOrHoldsNoRunIsAUsageError) {
  const fs::path dir = gaitlab_test::TempDir("view_usage");
  fs::create_directories(dir / "empty/deeper");
  WriteText(dir / "empty/deeper/config.yaml", "seed: 1\n");  // config.yaml alone is no run
  WriteText(dir / "file.txt", "x");
  WriteRun(dir / "runs/a", 1, true);
  struct Case {
    std::string args, message;
  };
  for (const Case& c :
       {Case{"view '" + (dir / "missing").string() + "'", "does not exist"},
        Case{"view '" + (dir / "empty").string() + "'", "holds no run folder"},
        Case{"view '" + (dir / "file.txt").string() + "'", "is not a folder"},
        Case{"view '" + (dir / "runs").string() + "' '" + (dir / "empty").string() + "'",
             "holds no run folder"},
        Case{"view '" + (dir / "runs").string() + "' --port 70000", "--port: expected a port"},
        Case{"view '" + (dir / "runs").string() + "' --live-port 0", "--live-port"},
        Case{"view", "RUNS_DIR"}}) {
    const gaitlab_test::Result r = gaitlab_test::Gaitlab(c.args, dir);
    EXPECT_EQ(r.exit_code, 2) << c.args << "\n" << r.err;
    EXPECT_NE((r.err + r.out).find(c.message), std::string::npos) << c.args << "\n" << r.err;
  }
  const gaitlab_test::Result help = gaitlab_test::Gaitlab("view --help", dir);
  EXPECT_EQ(help.exit_code, 0);
  for (const char* words : {"127.0.0.1", "RUNS_DIR", "--port", "overlay", "config diff"}) {
    EXPECT_NE(help.out.find(words), std::string::npos) << words << "\n" << help.out;
  }
  fs::remove_all(dir);
}

}  // namespace
