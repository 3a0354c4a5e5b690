#include "facecap/util/progress.h"

#include <gtest/gtest.h>

#include <sstream>

namespace facecap {
namespace {

TEST(ProgressBar, LineShowsCountRateAndTimeLeft) {
  std::ostringstream sink;
  ProgressBar bar("simulate", 300, "frames", sink, false, std::chrono::milliseconds(0));
  const std::string line = bar.Line(150, 10.0);
  EXPECT_NE(line.find("simulate"), std::string::npos);
  EXPECT_NE(line.find("150/300 frames"), std::string::npos);
  EXPECT_NE(line.find("15.0 frames/s"), std::string::npos);
  EXPECT_NE(line.find("0:10 left"), std::string::npos);  // 150 frames at 15/s.
  EXPECT_NE(line.find("[" + std::string(15, '#') + std::string(15, '.') + "]"), std::string::npos);
}

TEST(ProgressBar, PlainModeWritesWholeLinesAndFinishesOnce) {
  std::ostringstream sink;
  {
    ProgressBar bar("track", 4, "frames", sink, false, std::chrono::milliseconds(0));
    for (int i = 1; i <= 4; ++i) bar.Update(i);
    bar.Finish();
  }
  const std::string text = sink.str();
  EXPECT_EQ(text.find('\r'), std::string::npos);
  EXPECT_NE(text.find("4/4 frames"), std::string::npos);
  // Four updates with no interval plus one final line; the destructor adds none.
  EXPECT_EQ(std::count(text.begin(), text.end(), '\n'), 5);
}

TEST(ProgressBar, LiveModeRedrawsInPlace) {
  std::ostringstream sink;
  {
    ProgressBar bar("calibrate", 10, "views", sink, true, std::chrono::milliseconds(0));
    bar.Update(10);
  }
  const std::string text = sink.str();
  EXPECT_EQ(text.front(), '\r');
  EXPECT_EQ(std::count(text.begin(), text.end(), '\n'), 1);
  EXPECT_NE(text.find("10/10 views"), std::string::npos);
}

}  // namespace
}  // namespace facecap
