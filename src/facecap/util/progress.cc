#include "facecap/util/progress.h"

#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <iostream>

namespace facecap {
namespace {

constexpr int kBarWidth = 30;

std::string FormatDuration(double seconds) {
  const int total = static_cast<int>(seconds + 0.5);
  char text[32];
  if (total >= 3600) {
    std::snprintf(text, sizeof(text), "%dh%02dm", total / 3600, (total / 60) % 60);
  } else {
    std::snprintf(text, sizeof(text), "%d:%02d", total / 60, total % 60);
  }
  return text;
}

}  // namespace

ProgressBar::ProgressBar(std::string label, int64_t total, std::string unit)
    : ProgressBar(std::move(label), total, std::move(unit), std::cerr, ::isatty(STDERR_FILENO) == 1,
                  std::chrono::seconds(5)) {}

ProgressBar::ProgressBar(std::string label, int64_t total, std::string unit, std::ostream& stream,
                         bool live, std::chrono::milliseconds line_interval)
    : label_(std::move(label)),
      total_(std::max<int64_t>(total, 1)),
      unit_(std::move(unit)),
      stream_(stream),
      live_(live),
      interval_(live ? std::chrono::milliseconds(100) : line_interval),
      start_(std::chrono::steady_clock::now()),
      last_draw_(start_) {}

ProgressBar::~ProgressBar() { Finish(); }

std::string ProgressBar::Line(int64_t done, double elapsed_s) const {
  const double fraction = std::clamp(static_cast<double>(done) / total_, 0.0, 1.0);
  const int filled = static_cast<int>(fraction * kBarWidth);
  const double rate = elapsed_s > 0 ? done / elapsed_s : 0.0;
  std::string line = label_ + " [" + std::string(filled, '#') +
                     std::string(kBarWidth - filled, '.') + "] " + std::to_string(done) + "/" +
                     std::to_string(total_) + " " + unit_;
  char tail[96];
  const double left_s = rate > 0 ? (total_ - done) / rate : 0.0;
  std::snprintf(tail, sizeof(tail), " %.1f %s/s, %s left", rate, unit_.c_str(),
                FormatDuration(left_s).c_str());
  return line + tail;
}

void ProgressBar::Update(int64_t done) {
  done_ = done;
  const auto now = std::chrono::steady_clock::now();
  if (now - last_draw_ < interval_) return;
  last_draw_ = now;
  Draw(done, false);
}

void ProgressBar::Finish() {
  if (finished_) return;
  finished_ = true;
  Draw(done_, true);
}

void ProgressBar::Draw(int64_t done, bool final_draw) {
  const double elapsed_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  if (live_) {
    stream_ << '\r' << Line(done, elapsed_s) << "\033[K";
    if (final_draw) stream_ << '\n';
  } else {
    stream_ << Line(done, elapsed_s) << '\n';
  }
  stream_.flush();
}

}  // namespace facecap
