#include "progress.hpp"

#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <utility>

namespace voxroad::cli {

namespace {
constexpr int kBarWidth = 30;
constexpr auto kRedrawInterval = std::chrono::milliseconds(100);
}  // namespace

ProgressBar::ProgressBar(std::string label, std::size_t total, bool enabled)
    : label_(std::move(label)),
      total_(std::max<std::size_t>(total, 1)),
      enabled_(enabled && isatty(STDERR_FILENO)),
      start_(std::chrono::steady_clock::now()),
      last_draw_(start_ - kRedrawInterval) {}

ProgressBar::~ProgressBar() {
  if (!finished_ && enabled_ && done_ > 0) std::fputc('\n', stderr);
}

void ProgressBar::update(std::size_t done) {
  done_ = std::min(done, total_);
  if (!enabled_) return;
  const auto now = std::chrono::steady_clock::now();
  if (now - last_draw_ < kRedrawInterval) return;
  last_draw_ = now;
  draw();
}

void ProgressBar::finish() {
  if (finished_) return;
  done_ = total_;
  if (enabled_) {
    draw();
    std::fputc('\n', stderr);
  }
  finished_ = true;
}

void ProgressBar::draw() {
  const double fraction = static_cast<double>(done_) / static_cast<double>(total_);
  const int filled = static_cast<int>(fraction * kBarWidth);
  const double elapsed =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  std::string bar(static_cast<std::size_t>(filled), '#');
  bar.resize(kBarWidth, '.');
  // The estimate of the time left, once a twentieth is done (blank-padded over a longer one).
  char left[32] = "";
  if (fraction >= 0.05 && fraction < 1.0) {
    std::snprintf(left, sizeof left, ", ~%.0fs left", elapsed * (1.0 - fraction) / fraction);
  }
  std::fprintf(stderr, "\r%s [%s] %3d%% %zu/%zu %.1fs%-16s", label_.c_str(), bar.c_str(),
               static_cast<int>(fraction * 100.0), done_, total_, elapsed, left);
  std::fflush(stderr);
}

StageProgress::StageProgress(std::string command, bool enabled)
    : command_(std::move(command)), enabled_(enabled), terminal_(isatty(STDERR_FILENO) != 0) {}

StageProgress::~StageProgress() {
  end();
}

void StageProgress::report(const std::string& stage, double fraction) {
  if (!enabled_) return;
  constexpr std::size_t kSteps = 1000;
  if (stage != stage_) {
    end();
    stage_ = stage;
    start_ = std::chrono::steady_clock::now();
    if (terminal_) bar_ = std::make_unique<ProgressBar>(command_ + ": " + stage, kSteps, true);
  }
  if (bar_) bar_->update(static_cast<std::size_t>(std::clamp(fraction, 0.0, 1.0) * kSteps));
}

void StageProgress::end() {
  if (stage_.empty()) return;
  if (bar_) {
    bar_->finish();
    bar_.reset();
  } else {
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    std::fprintf(stderr, "voxroad %s: %s done in %.2f s\n", command_.c_str(), stage_.c_str(),
                 seconds);
    std::fflush(stderr);
  }
  stage_.clear();
}

}  // namespace voxroad::cli
