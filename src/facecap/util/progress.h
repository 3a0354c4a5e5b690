#pragma once

// A progress bar on stderr for long work: a live bar redrawn in place when stderr is a
// terminal, otherwise one plain line every few seconds (logs and CI stay readable). Shows the
// rate in items per second and the time left.

#include <chrono>
#include <cstdint>
#include <iosfwd>
#include <string>

namespace facecap {

class ProgressBar {
 public:
  // label: "simulate"; total: number of items (frames); unit: "frames".
  ProgressBar(std::string label, int64_t total, std::string unit = "frames");
  // For tests: writes to `stream` and treats it as a terminal when `live`.
  ProgressBar(std::string label, int64_t total, std::string unit, std::ostream& stream, bool live,
              std::chrono::milliseconds line_interval);
  ~ProgressBar();
  ProgressBar(const ProgressBar&) = delete;
  ProgressBar& operator=(const ProgressBar&) = delete;

  // `done` items are finished; redraws when enough time has passed since the last draw.
  void Update(int64_t done);
  // Draws the final state once; called by the destructor if not called before.
  void Finish();

  // The text of one draw, exposed for tests: "label [####....] 12/300 frames 41.2 frames/s ...".
  std::string Line(int64_t done, double elapsed_s) const;

 private:
  void Draw(int64_t done, bool final_draw);

  std::string label_;
  int64_t total_;
  std::string unit_;
  std::ostream& stream_;
  bool live_;
  std::chrono::milliseconds interval_;
  std::chrono::steady_clock::time_point start_;
  std::chrono::steady_clock::time_point last_draw_;
  int64_t done_ = 0;
  bool finished_ = false;
};

}  // namespace facecap
