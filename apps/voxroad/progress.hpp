// Progress of long commands on stderr: a bar on a terminal; for commands that run in stages, a
// line per stage otherwise. Nothing with --quiet.
#pragma once

#include <chrono>
#include <cstddef>
#include <memory>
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

/// Progress of a command that runs in stages (load, cover, graph, ..., write). On a terminal, a
/// bar per stage with its time and, once a twentieth is done, an estimate of the time left;
/// otherwise one line per stage when it ends ("voxroad build: cover done in 1.23 s").
class StageProgress {
 public:
  /// @param command names the lines ("build"); enabled false for --quiet.
  StageProgress(std::string command, bool enabled);
  ~StageProgress();
  StageProgress(const StageProgress&) = delete;
  StageProgress& operator=(const StageProgress&) = delete;

  /// `fraction` (0..1) of `stage` is done; a stage other than the running one ends that one
  /// and starts.
  void report(const std::string& stage, double fraction);
  /// Ends the running stage.
  void end();

 private:
  std::string command_;
  bool enabled_;
  bool terminal_;
  std::string stage_;
  std::unique_ptr<ProgressBar> bar_;
  std::chrono::steady_clock::time_point start_;
};

}  // namespace voxroad::cli
