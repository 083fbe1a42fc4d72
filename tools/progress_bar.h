// Progress of long work (dataset generation, scoring) on stderr: a bar with rate and ETA that
// redraws in place on a terminal, or one plain line every few seconds otherwise (logs, CI).
#pragma once

#include <chrono>
#include <cstdio>
#include <mutex>
#include <string>

namespace palletlab::tools {

class ProgressBar {
 public:
  // `total` units of work named `unit` ("frames"); `stream` is where it draws (stderr).
  ProgressBar(std::string label, long total, std::string unit, std::FILE* stream = stderr);
  ~ProgressBar();
  ProgressBar(const ProgressBar&) = delete;
  ProgressBar& operator=(const ProgressBar&) = delete;

  // Reports that `done` units are finished (thread-safe; redraws at most ~10 times a second).
  void Update(long done);
  // Draws the final state and ends the line.
  void Finish();

  // "1:02:03", "4:05" or "12s" for a duration in seconds.
  static std::string FormatDuration(double seconds);
  // The text of the bar for `done` of `total` after `elapsed_s` seconds, `width` characters wide.
  static std::string Render(const std::string& label,
                            long done,
                            long total,
                            const std::string& unit,
                            double elapsed_s,
                            int width,
                            bool terminal);

 private:
  void Draw(bool force);

  std::string label_;
  long total_;
  std::string unit_;
  std::FILE* stream_;
  bool terminal_;
  bool finished_ = false;
  long done_ = 0;
  std::chrono::steady_clock::time_point start_;
  std::chrono::steady_clock::time_point last_draw_;
  std::mutex mutex_;
};

}  // namespace palletlab::tools
