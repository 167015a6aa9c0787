#include "app/lab/progress.h"

#include <algorithm>
#include <cstdio>

#include <spdlog/spdlog.h>
#include <unistd.h>

namespace app::lab {
namespace {

constexpr int kBarWidth = 28;

std::string FormatDuration(double s) {
  char buf[32];
  if (s < 0 || s > 1e7) return "--:--";
  const int total = static_cast<int>(s + 0.5);
  if (total >= 3600) {
    std::snprintf(buf, sizeof(buf), "%d:%02d:%02d", total / 3600, total / 60 % 60, total % 60);
  } else {
    std::snprintf(buf, sizeof(buf), "%02d:%02d", total / 60, total % 60);
  }
  return buf;
}

}  // namespace

Progress::Progress(std::string label, long long total, std::string unit, ProgressConfig config)
    : label_(std::move(label)),
      total_(total),
      unit_(std::move(unit)),
      config_(config),
      tty_(isatty(STDERR_FILENO) == 1),
      start_(std::chrono::steady_clock::now()),
      last_draw_(start_) {}

void Progress::Update(long long done, const std::string& status) {
  const auto now = std::chrono::steady_clock::now();
  const double since = std::chrono::duration<double>(now - last_draw_).count();
  if (since < (tty_ ? config_.redraw_interval_s : config_.log_interval_s)) return;
  last_draw_ = now;
  Draw(done, status, false);
}

void Progress::Finish(long long done, const std::string& status) {
  Draw(done, status, true);
}

void Progress::Draw(long long done, const std::string& status, bool final) {
  const double elapsed =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  const double fraction = total_ > 0 ? std::clamp(double(done) / double(total_), 0.0, 1.0) : 0.0;
  const double left = fraction > 0 ? elapsed * (1 - fraction) / fraction : -1;
  if (!tty_) {
    spdlog::info("{} {}/{} {}  {}  elapsed {}  left {}", label_, done, total_, unit_, status,
                 FormatDuration(elapsed), final ? "00:00" : FormatDuration(left));
    return;
  }
  const int filled = static_cast<int>(fraction * kBarWidth);
  std::string bar(filled, '#');
  bar.resize(kBarWidth, '.');
  std::fprintf(stderr, "\r\033[K%s [%s] %lld/%lld %s  %s  %s<%s", label_.c_str(), bar.c_str(), done,
               total_, unit_.c_str(), status.c_str(), FormatDuration(elapsed).c_str(),
               final ? "00:00" : FormatDuration(left).c_str());
  if (final) std::fputc('\n', stderr);
  std::fflush(stderr);
}

}  // namespace app::lab
