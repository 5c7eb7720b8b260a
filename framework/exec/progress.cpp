#include "exec/progress.hpp"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <string_view>

#include <fmt/format.h>

namespace rsoi::framework {

std::string EtaText(double seconds) {
  const auto s = static_cast<long long>(std::ceil(std::max(seconds, 0.0)));
  if (s < 60) return fmt::format("{} s", s);
  if (s < 3600) return fmt::format("{} min {:02} s", s / 60, s % 60);
  return fmt::format("{} h {:02} min", s / 3600, (s % 3600) / 60);
}

std::string ProgressText(TimeNs now, TimeNs end, double wall_elapsed_s) {
  if (end <= 0) return fmt::format("t = {:.2f} s", ToSeconds(now));
  const double speed = ToSeconds(now) / std::max(wall_elapsed_s, 1e-9);
  const std::string head =
      fmt::format("t = {:.2f} / {:.2f} s ({:.0f} %, {:.1f}x real time, ", ToSeconds(now), ToSeconds(end),
                  100.0 * static_cast<double>(now) / static_cast<double>(end), speed);
  if (now >= end) return head + EtaText(wall_elapsed_s) + ")";
  if (now <= 0) return head + "ETA unknown)";
  return head + "ETA " + EtaText(ToSeconds(end - now) / speed) + ")";
}

bool ShouldRedrawInPlace(int fd) {
  if (isatty(fd) == 0) return false;
  const char* term = std::getenv("TERM");
  return term == nullptr || std::string_view(term) != "dumb";
}

void ProgressLine::Show(std::string text) {
  std::lock_guard<std::mutex> lock(mutex_);
  text_ = std::move(text);
  shown_ = true;
  Draw();
}

void ProgressLine::Finish() {
  std::lock_guard<std::mutex> lock(mutex_);
  if (!shown_) return;
  out_ << "\n" << std::flush;
  shown_ = false;
  text_.clear();
}

void ProgressLine::Interrupt(const std::function<void()>& write) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (shown_) out_ << "\r\x1b[K" << std::flush;
  write();
  if (shown_) Draw();
}

bool ProgressLine::shown() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return shown_;
}

void ProgressLine::Draw() { out_ << "\r" << text_ << "\x1b[K" << std::flush; }

void ProgressAwareSink::sink_it_(const spdlog::details::log_msg& msg) {
  line_.Interrupt([&] {
    inner_->log(msg);
    inner_->flush();
  });
}

}  // namespace rsoi::framework
