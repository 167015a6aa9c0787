// The live server against clients that do not play fair (issue 24): a body or a header block of
// any size is refused before it is read, slow clients do not take the page and STOP away from the
// user nor keep the process alive after its work, and `?since=` takes a count or nothing.

#include <atomic>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include <arpa/inet.h>
#include <fcntl.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include "tests/app/gaitlab_process.h"
#include "tests/app/live_client.h"
#include "tests/app/real_rig.h"

namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;
using gaitlab_test::Background;
using gaitlab_test::Slurp;
using gaitlab_test::TempDir;
using gaitlab_test::WaitUntil;

// A training run with a page that goes on until STOP (the wall-clock bound only ends a broken one).
struct PageRun {
  explicit PageRun(const std::string& name) : dir(TempDir(name)) {
    gaitlab_test::WriteText(dir / "tiny.yaml", gaitlab_test::kTinyExperiment);
    process = std::make_unique<Background>(
        "run tiny.yaml --out runs --live 0 --set train.max_attempts=100000 "
        "--set train.max_wall_s=120",
        dir, dir / "out", dir / "err");
    port = gaitlab_test::WaitForLivePort(dir / "err", *process);
  }
  ~PageRun() {
    process.reset();
    fs::remove_all(dir);
  }
  std::string Err() const { return Slurp(dir / "err"); }
  // The process's resident memory, MiB.
  double ResidentMib() const {
    std::ifstream status("/proc/" + std::to_string(process->pid()) + "/status");
    for (std::string line; std::getline(status, line);) {
      if (line.rfind("VmRSS:", 0) == 0) return std::stod(line.substr(6)) / 1024.0;
    }
    return -1.0;
  }

  fs::path dir;
  std::unique_ptr<Background> process;
  int port = 0;
};

// A non-blocking TCP connection to 127.0.0.1:port.
int Connect(int port) {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in address{};
  address.sin_family = AF_INET;
  address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  address.sin_port = htons(static_cast<std::uint16_t>(port));
  if (::connect(fd, reinterpret_cast<sockaddr*>(&address), sizeof address) != 0) {
    ::close(fd);
    return -1;
  }
  ::fcntl(fd, F_SETFL, ::fcntl(fd, F_GETFL) | O_NONBLOCK);
  return fd;
}

// Sends `head`, then `filler` over and over, up to `bytes` in all or until the server stops taking
// them for `patience`, closes or answers. Returns what the server answered ("" if nothing) and how
// many bytes it took.
std::pair<std::string, std::size_t> Flood(int port, const std::string& head,
                                          const std::string& filler, std::size_t bytes,
                                          std::chrono::milliseconds patience) {
  const int fd = Connect(port);
  if (fd < 0) return {"", 0};
  std::size_t sent = 0;
  std::string answer;
  std::string pending = head;
  Clock::time_point last_progress = Clock::now();
  while (sent < bytes && Clock::now() - last_progress < patience) {
    if (pending.empty()) pending = filler;
    const ssize_t n = ::send(fd, pending.data(), pending.size(), MSG_NOSIGNAL);
    if (n > 0) {
      sent += static_cast<std::size_t>(n);
      pending.erase(0, static_cast<std::size_t>(n));
      last_progress = Clock::now();
    } else if (n < 0 && errno != EAGAIN && errno != EWOULDBLOCK) {
      break;  // the server closed the connection
    } else {
      pollfd p{fd, POLLOUT | POLLIN, 0};
      ::poll(&p, 1, 20);
      if (p.revents & (POLLIN | POLLHUP | POLLERR)) break;
    }
  }
  pollfd p{fd, POLLIN, 0};
  if (::poll(&p, 1, 2000) > 0) {
    char buffer[512];
    const ssize_t n = ::recv(fd, buffer, sizeof buffer, 0);
    if (n > 0) answer.assign(buffer, static_cast<std::size_t>(n));
  }
  ::close(fd);
  return {answer, sent};
}

TEST(LiveLimits, BodiesAndHeadersOfAnySizeAreRefusedBeforeTheyAreRead) {
  PageRun run("live_flood");
  ASSERT_GT(run.port, 0) << run.Err();
  const std::string host = "Host: 127.0.0.1:" + std::to_string(run.port) + "\r\n";
  const double resident_before = run.ResidentMib();
  constexpr std::size_t kFlood = std::size_t{256} << 20;  // 256 MiB offered each time
  const std::string filler(1 << 16, 'x');

  // A body announced as 1 GiB, to a path with no body and to an unknown one.
  for (const char* path : {"/api/status", "/nowhere", "/api/stop"}) {
    const auto [answer, taken] = Flood(
        run.port,
        std::string("POST ") + path + " HTTP/1.1\r\n" + host + "Content-Length: 1073741824\r\n\r\n",
        filler, kFlood, std::chrono::milliseconds(1500));
    EXPECT_LT(taken, std::size_t{64} << 20) << path << ": the server read the body";
  }
  // A small body is refused whole, with its status (a large one's answer may be lost to the
  // reset of a connection closed with unread bytes).
  {
    const auto [answer, taken] =
        Flood(run.port, "POST /nowhere HTTP/1.1\r\n" + host + "Content-Length: 1000\r\n\r\n",
              std::string(1000, 'x'), 1000, std::chrono::milliseconds(1500));
    EXPECT_EQ(answer.rfind("HTTP/1.1 413", 0), 0u) << answer;
  }
  // The same as a chunked body.
  {
    const auto [answer, taken] =
        Flood(run.port, "POST /nowhere HTTP/1.1\r\n" + host + "Transfer-Encoding: chunked\r\n\r\n",
              "10000\r\n" + filler + "\r\n", kFlood, std::chrono::milliseconds(1500));
    EXPECT_LT(taken, std::size_t{64} << 20) << "the server read the chunked body";
  }
  // Headers without end: many short lines, and one line without a newline.
  for (const std::string& lines :
       {std::string("X-Filler: " + std::string(100, 'y') + "\r\n"), std::string(1 << 16, 'z')}) {
    const auto [answer, taken] = Flood(run.port, "GET /api/status HTTP/1.1\r\n" + host, lines,
                                       kFlood, std::chrono::milliseconds(1500));
    EXPECT_LT(taken, std::size_t{64} << 20) << "the server read the headers";
  }
  EXPECT_LT(run.ResidentMib() - resident_before, 64.0) << "the floods stayed in memory";

  // The page is still served, and the run still trains.
  auto client = gaitlab_test::LiveClient(run.port);
  const httplib::Result page = client->Get("/");
  ASSERT_TRUE(page);
  EXPECT_EQ(page->status, 200);
  EXPECT_TRUE(run.process->running()) << run.Err();
}

TEST(LiveLimits, SlowClientsLeaveThePageAndStopReachableAndTheRunEndsPromptly) {
  PageRun run("live_slow");
  ASSERT_GT(run.port, 0) << run.Err();
  // Sixteen clients, twice the server's threads, each sending a header byte every 1.5 s, for as
  // long as the test lasts (they reconnect when dropped).
  constexpr int kSlowClients = 16;
  std::atomic<bool> done{false};
  std::thread drip([&] {
    std::vector<int> fds(kSlowClients, -1);
    const std::string request = "GET /api/status HTTP/1.1\r\nHost: 127.0.0.1\r\nX-Slow: ";
    std::vector<std::size_t> at(kSlowClients, 0);
    while (!done) {
      for (int i = 0; i < kSlowClients; ++i) {
        if (fds[i] < 0) {
          fds[i] = Connect(run.port);
          at[i] = 0;
        }
        if (fds[i] < 0) continue;
        const char byte = at[i] < request.size() ? request[at[i]] : 'a';
        if (::send(fds[i], &byte, 1, MSG_NOSIGNAL) != 1) {
          ::close(fds[i]);
          fds[i] = -1;
        }
        ++at[i];
      }
      for (int k = 0; k < 150 && !done; ++k)
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    for (int fd : fds) {
      if (fd >= 0) ::close(fd);
    }
  });
  std::this_thread::sleep_for(std::chrono::seconds(2));  // the slow clients hold the threads

  httplib::Client client("127.0.0.1", run.port);
  client.set_connection_timeout(5);
  client.set_read_timeout(5);
  const httplib::Result page = client.Get("/");
  ASSERT_TRUE(page) << "the page is unreachable behind slow clients";
  EXPECT_EQ(page->status, 200);
  const std::string token = gaitlab_test::PageToken(page->body);
  const httplib::Result stop =
      client.Post("/api/stop", {{"X-Gaitlab-Token", token}}, "", "text/plain");
  ASSERT_TRUE(stop) << "STOP is unreachable behind slow clients";
  EXPECT_EQ(stop->status, 200);

  // The run ends after its attempt, and its server does not wait for the slow clients.
  const Clock::time_point stopped = Clock::now();
  EXPECT_TRUE(WaitUntil([&] { return !run.process->running(); }, std::chrono::seconds(10)))
      << "still running 10 s after STOP";
  EXPECT_LT(Clock::now() - stopped, std::chrono::seconds(10));
  done = true;
  drip.join();
  EXPECT_NE(run.Err().find("interrupted after attempt"), std::string::npos) << run.Err();
}

TEST(LiveLimits, SinceTakesACountAndRefusesEverythingElse) {
  PageRun run("live_since");
  ASSERT_GT(run.port, 0) << run.Err();
  auto client = gaitlab_test::LiveClient(run.port);
  for (const char* bad : {"abc", "0x10", "nan", "NaN", "inf", "1e3", "-1", "+5", "3.5", " 7",
                          "99999999999999999999999", "1000000000000000", ""}) {
    for (const char* path : {"/api/attempts", "/api/cycles", "/api/samples"}) {
      const httplib::Result r = client->Get(
          (std::string(path) + "?since=" + httplib::detail::encode_query_param(bad)).c_str());
      ASSERT_TRUE(r) << path << " since=" << bad;
      EXPECT_EQ(r->status, 400) << path << " since='" << bad << "'";
      EXPECT_NE(r->body.find("since: expected a whole number"), std::string::npos) << r->body;
    }
  }
  for (const char* good : {"0", "3", "999999999999999"}) {
    const httplib::Result r = client->Get((std::string("/api/attempts?since=") + good).c_str());
    ASSERT_TRUE(r);
    EXPECT_EQ(r->status, 200) << good;
  }
  const httplib::Result events = client->Get("/events?since=0x5");
  ASSERT_TRUE(events);
  EXPECT_EQ(events->status, 400);
}

}  // namespace
