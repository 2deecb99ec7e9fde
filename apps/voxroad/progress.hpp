// A progress bar on stderr for long commands (silent when stderr is not a terminal or --quiet).
#pragma once

#include <chrono>
#include <cstddef>
#include <string>

namespace voxroad::cli {

class ProgressBar {
 public:
  /// @param enabled false for --quiet; the bar also stays silent when stderr is not a terminal.
  ProgressBar(std::string label, std::size_t total, bool enabled);
  ~ProgressBar();
  ProgressBar(const ProgressBar&) = delete;
  ProgressBar& operator=(const ProgressBar&) = delete;

  /// Sets the number of finished units and redraws at most every 100 ms.
  void update(std::size_t done);
  /// Draws the full bar and ends the line.
  void finish();

 private:
  void draw();

  std::string label_;
  std::size_t total_;
  std::size_t done_ = 0;
  bool enabled_;
  bool finished_ = false;
  std::chrono::steady_clock::time_point start_;
  std::chrono::steady_clock::time_point last_draw_;
};

}  // namespace voxroad::cli
