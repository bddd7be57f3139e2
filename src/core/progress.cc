#include "g2p/core/progress.h"

#include <unistd.h>

#include <cmath>
#include <cstdio>

#include <fmt/format.h>

namespace g2p {

std::string FormatDuration(double s) {
  if (!std::isfinite(s) || s < 0) return "?";
  if (s < 60) return fmt::format("{:.1f}s", s);
  const int64_t total = static_cast<int64_t>(std::lround(s));
  if (total < 3600) return fmt::format("{}m{:02d}s", total / 60, total % 60);
  return fmt::format("{}h{:02d}m", total / 3600, (total % 3600) / 60);
}

Progress::Progress(std::string label, int64_t total, std::string unit, double period_s)
    : label_(std::move(label)),
      unit_(std::move(unit)),
      total_(total),
      period_s_(period_s),
      tty_(::isatty(STDERR_FILENO) == 1),
      start_(std::chrono::steady_clock::now()),
      last_print_(start_) {}

Progress::~Progress() { Finish(); }

std::string Progress::Line(double elapsed) const {
  const double rate = elapsed > 0 ? done_ / elapsed : 0.0;
  std::string line = label_;
  if (total_ > 0) {
    const double frac = std::min(1.0, static_cast<double>(done_) / total_);
    if (tty_) {
      constexpr int kWidth = 24;
      const int filled = static_cast<int>(frac * kWidth);
      line += " [" + std::string(filled, '#') + std::string(kWidth - filled, '.') + "]";
    }
    line += fmt::format(" {}/{} {} ({:.0f}%)", done_, total_, unit_, 100.0 * frac);
  } else {
    line += fmt::format(" {} {}", done_, unit_);
  }
  if (rate >= 1.0)
    line += fmt::format(" {:.1f} {}/s", rate, unit_);
  else if (rate > 0)
    line += fmt::format(" {:.2f} s/{}", 1.0 / rate, unit_);
  line += " elapsed " + FormatDuration(elapsed);
  if (total_ > 0 && rate > 0 && done_ < total_)
    line += " ETA " + FormatDuration((total_ - done_) / rate);
  if (!suffix_.empty()) line += " | " + suffix_;
  return line;
}

void Progress::Update(int64_t done, const std::string& suffix) {
  done_ = done;
  suffix_ = suffix;
  const auto now = std::chrono::steady_clock::now();
  const double since = std::chrono::duration<double>(now - last_print_).count();
  // a terminal redraws often; logs get a line per period
  if (tty_ ? since >= 0.1 : since >= period_s_) {
    last_print_ = now;
    Print(false);
  }
}

void Progress::Finish(const std::string& suffix) {
  if (finished_) return;
  finished_ = true;
  if (!suffix.empty()) suffix_ = suffix;
  Print(true);
}

void Progress::Print(bool final) {
  const double elapsed =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  const std::string line = Line(elapsed);
  if (tty_)
    std::fprintf(stderr, "\r\033[2K%s%s", line.c_str(), final ? "\n" : "");
  else
    std::fprintf(stderr, "%s\n", line.c_str());
  std::fflush(stderr);
}

}  // namespace g2p
