#pragma once
/// Progress for long work. On a terminal: a bar redrawn in place with count, rate and ETA. When
/// stderr is not a TTY (CI, logs): one plain line every `period_s` seconds and one at the end.

#include <chrono>
#include <cstdint>
#include <string>

namespace g2p {

class Progress {
 public:
  /// `total` <= 0 means unknown (no bar, no ETA). `unit` names what is counted ("episodes").
  Progress(std::string label, int64_t total, std::string unit = "it", double period_s = 5.0);
  ~Progress();
  Progress(const Progress&) = delete;
  Progress& operator=(const Progress&) = delete;

  /// Sets the count done so far and an optional status suffix ("loss 0.12").
  void Update(int64_t done, const std::string& suffix = "");
  void Increment(const std::string& suffix = "") { Update(done_ + 1, suffix); }
  /// Prints the final line (idempotent; the destructor calls it).
  void Finish(const std::string& suffix = "");

  /// The line that would be printed now (for tests).
  std::string Line(double elapsed_s) const;
  int64_t done() const { return done_; }

  /// Forces plain-line mode regardless of the terminal (tests, logs).
  void set_tty(bool tty) { tty_ = tty; }

 private:
  void Print(bool final);

  std::string label_, unit_, suffix_;
  int64_t total_ = 0, done_ = 0;
  double period_s_ = 5.0;
  bool tty_ = false, finished_ = false;
  std::chrono::steady_clock::time_point start_, last_print_;
};

/// "1h02m", "3m05s", "12.3s".
std::string FormatDuration(double seconds);

}  // namespace g2p
