#include "facecap/detect/marker_cores.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <set>

namespace facecap {
namespace {

// A row of pixels from a profile of grey levels: x = index, y = 0.
std::vector<CorePixel> Profile(const std::vector<int>& values) {
  std::vector<CorePixel> pixels;
  for (size_t x = 0; x < values.size(); ++x) pixels.push_back({static_cast<int>(x), 0, values[x]});
  return pixels;
}

std::set<std::set<std::pair<int, int>>> AsSets(const std::vector<CorePixel>& pixels,
                                               const std::vector<std::vector<int>>& cores) {
  std::set<std::set<std::pair<int, int>>> sets;
  for (const auto& core : cores) {
    std::set<std::pair<int, int>> set;
    for (const int i : core) set.insert({pixels[i].x, pixels[i].y});
    sets.insert(set);
  }
  return sets;
}

TEST(MarkerCores, TwoPeaksMeetingAtADeepSaddleAreTwoCoresAboveTheirCuts) {
  // Faintest 100; peaks 200 and 180; saddle 140, 40 below the lower peak. Cuts at three
  // quarters: 175 and 160.
  const std::vector<CorePixel> pixels =
      Profile({100, 130, 170, 190, 200, 195, 176, 140, 165, 180, 170, 150, 110});
  MarkerCoresScratch scratch;
  const std::vector<std::vector<int>> cores = MarkerCores(pixels, 20, scratch);
  ASSERT_EQ(cores.size(), 2u);
  const std::set<std::set<std::pair<int, int>>> expected = {{{3, 0}, {4, 0}, {5, 0}, {6, 0}},
                                                            {{8, 0}, {9, 0}, {10, 0}}};
  EXPECT_EQ(AsSets(pixels, cores), expected);
}

TEST(MarkerCores, ShallowMaximaJoinTheirMarkersCore) {
  // Noise on the plateau: maxima 5 grey levels deep, and a saddle 15 deep, under min_depth 20.
  const std::vector<CorePixel> pixels =
      Profile({100, 150, 195, 190, 196, 191, 197, 182, 195, 160, 100});
  MarkerCoresScratch scratch;
  const std::vector<std::vector<int>> cores = MarkerCores(pixels, 20, scratch);
  ASSERT_EQ(cores.size(), 1u);
  EXPECT_EQ(cores[0].size(), 7u);  // x = 2..8, all above the cut at 172.75.
  // With min_depth 10 the saddle of 15 (182 under 197 and 195) splits them.
  EXPECT_EQ(MarkerCores(pixels, 10, scratch).size(), 2u);
}

TEST(MarkerCores, NoCoreWhereNothingStandsAboveTheRegion) {
  MarkerCoresScratch scratch;
  EXPECT_TRUE(MarkerCores(Profile({100, 110, 120, 115, 105}), 20, scratch).empty());
  EXPECT_TRUE(MarkerCores({}, 20, scratch).empty());
}

TEST(MarkerCores, TheCoresDependOnThePixelsNotOnTheirOrder) {
  // Two blurred discs side by side in 2-D, with plateaus of equal grey (ties); in raster order
  // first (the counting sort), then shuffled (the comparison sort).
  std::vector<CorePixel> pixels;
  for (int y = 0; y < 12; ++y)
    for (int x = 0; x < 24; ++x) {
      const double a = std::hypot(x - 6.0, y - 6.0), b = std::hypot(x - 17.0, y - 6.0);
      const double value =
          100 + 100 * std::max(std::clamp(4.5 - a, 0.0, 1.0), std::clamp(4.5 - b, 0.0, 1.0));
      pixels.push_back({x, y, static_cast<int>(std::lround(value))});
    }
  MarkerCoresScratch scratch;
  const auto expected = AsSets(pixels, MarkerCores(pixels, 20, scratch));
  EXPECT_EQ(expected.size(), 2u);
  std::mt19937 rng(5);
  for (int round = 0; round < 5; ++round) {
    std::shuffle(pixels.begin(), pixels.end(), rng);
    EXPECT_EQ(AsSets(pixels, MarkerCores(pixels, 20, scratch)), expected) << "round " << round;
  }
}

}  // namespace
}  // namespace facecap
