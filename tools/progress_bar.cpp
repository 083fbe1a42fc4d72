#include "tools/progress_bar.h"

#include <fmt/format.h>
#include <sys/ioctl.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>

namespace palletlab::tools {
namespace {

int TerminalWidth(std::FILE* stream) {
  winsize size{};
  if (ioctl(fileno(stream), TIOCGWINSZ, &size) == 0 && size.ws_col > 20) return size.ws_col;
  return 80;
}

}  // namespace

ProgressBar::ProgressBar(std::string label, long total, std::string unit, std::FILE* stream)
    : label_(std::move(label)),
      total_(std::max(0L, total)),
      unit_(std::move(unit)),
      stream_(stream),
      terminal_(isatty(fileno(stream)) != 0),
      start_(std::chrono::steady_clock::now()),
      last_draw_(start_) {}

ProgressBar::~ProgressBar() { Finish(); }

void ProgressBar::Update(long done) {
  std::lock_guard<std::mutex> lock(mutex_);
  done_ = std::clamp(done, 0L, total_);
  Draw(false);
}

void ProgressBar::Finish() {
  std::lock_guard<std::mutex> lock(mutex_);
  if (finished_) return;
  finished_ = true;
  Draw(true);
  if (terminal_) std::fputc('\n', stream_);
  std::fflush(stream_);
}

std::string ProgressBar::FormatDuration(double seconds) {
  if (!std::isfinite(seconds) || seconds < 0) return "?";
  const long s = std::lround(seconds);
  if (s < 60) return fmt::format("{}s", s);
  if (s < 3600) return fmt::format("{}:{:02}", s / 60, s % 60);
  return fmt::format("{}:{:02}:{:02}", s / 3600, s / 60 % 60, s % 60);
}

std::string ProgressBar::Render(const std::string& label,
                                long done,
                                long total,
                                const std::string& unit,
                                double elapsed_s,
                                int width,
                                bool terminal) {
  const double fraction = total > 0 ? static_cast<double>(done) / total : 1.0;
  const double rate = elapsed_s > 0 ? done / elapsed_s : 0.0;
  const std::string eta =
      done >= total ? "done"
                    : (rate > 0 ? "ETA " + FormatDuration((total - done) / rate) : "ETA ?");
  const std::string tail = fmt::format(" {}/{} {} {:5.1f}% {:.2f} {}/s, {} elapsed, {}",
                                       done,
                                       total,
                                       unit,
                                       100.0 * fraction,
                                       rate,
                                       unit,
                                       FormatDuration(elapsed_s),
                                       eta);
  if (!terminal) return label + ":" + tail;
  const int bar_width = std::max(10, width - static_cast<int>(label.size() + tail.size()) - 4);
  const int filled = static_cast<int>(std::floor(fraction * bar_width));
  return fmt::format(
      "{} [{}{}]{}", label, std::string(filled, '#'), std::string(bar_width - filled, '.'), tail);
}

void ProgressBar::Draw(bool force) {
  const auto now = std::chrono::steady_clock::now();
  const double since_draw = std::chrono::duration<double>(now - last_draw_).count();
  // Terminals redraw ten times a second; logs get a line every ten seconds.
  if (!force && since_draw < (terminal_ ? 0.1 : 10.0)) return;
  last_draw_ = now;
  const double elapsed = std::chrono::duration<double>(now - start_).count();
  const std::string text =
      Render(label_, done_, total_, unit_, elapsed, TerminalWidth(stream_), terminal_);
  if (terminal_) {
    std::fprintf(stream_, "\r%s\x1b[K", text.c_str());
  } else {
    std::fprintf(stream_, "%s\n", text.c_str());
  }
  std::fflush(stream_);
}

}  // namespace palletlab::tools
