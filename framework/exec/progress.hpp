#pragma once
/// @file
/// The progress reports of `rsoi run`: their text (simulated time, share done, speed, ETA) and
/// where they go. On a terminal one line is redrawn in place, so a three-minute run does not
/// scroll the screen away; anywhere else (a file, a pipe, a CI log) each report is a log line,
/// as `tail` and `grep` expect.

#include <functional>
#include <memory>
#include <mutex>
#include <ostream>
#include <string>

#include <spdlog/sinks/base_sink.h>

#include "rsoi/time.hpp"

namespace rsoi::framework {

/// "28 s", "2 min 05 s", "1 h 02 min": a wall time in whole seconds (rounded up), as a person reads it.
std::string EtaText(double seconds);

/// One report: "t = 18.00 / 180.00 s (10 %, 5.8x real time, ETA 28 s)". `end` 0 means the run
/// has no end ("t = 18.00 s"); at or past the end the ETA gives way to the wall time taken
/// ("t = 180.00 / 180.00 s (100 %, 5.8x real time, 31 s)").
std::string ProgressText(TimeNs now, TimeNs end, double wall_elapsed_s);

/// True when progress written to `fd` should be redrawn in place: `fd` is a terminal and TERM
/// is not "dumb" (Emacs shells, some CI runners).
bool ShouldRedrawInPlace(int fd);

/// One status line on a terminal, redrawn in place ("\r", the text, erase to the end of the
/// line). Thread-safe. Other output to the same terminal goes through Interrupt(), which clears
/// the line, writes, and redraws it underneath.
class ProgressLine {
 public:
  explicit ProgressLine(std::ostream& terminal) : out_(terminal) {}
  ProgressLine(const ProgressLine&) = delete;
  ProgressLine& operator=(const ProgressLine&) = delete;

  /// Replaces the line's text.
  void Show(std::string text);
  /// Leaves the line as it is and moves to the next one; nothing when no line is shown.
  void Finish();
  /// Runs `write` (which writes whole lines to the same terminal) with the line cleared first
  /// and redrawn after.
  void Interrupt(const std::function<void()>& write);
  bool shown() const;

 private:
  void Draw();
  mutable std::mutex mutex_;
  std::ostream& out_;
  std::string text_;
  bool shown_ = false;
};

/// A log sink that keeps a ProgressLine intact: each message is written to `inner` through
/// ProgressLine::Interrupt. Pattern and formatter changes go to `inner`.
class ProgressAwareSink final : public spdlog::sinks::base_sink<std::mutex> {
 public:
  ProgressAwareSink(spdlog::sink_ptr inner, ProgressLine& line) : inner_(std::move(inner)), line_(line) {}

 protected:
  void sink_it_(const spdlog::details::log_msg& msg) override;
  void flush_() override { inner_->flush(); }
  void set_pattern_(const std::string& pattern) override { inner_->set_pattern(pattern); }
  void set_formatter_(std::unique_ptr<spdlog::formatter> formatter) override {
    inner_->set_formatter(std::move(formatter));
  }

 private:
  spdlog::sink_ptr inner_;
  ProgressLine& line_;
};

}  // namespace rsoi::framework
