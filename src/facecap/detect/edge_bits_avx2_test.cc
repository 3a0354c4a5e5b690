#include "facecap/detect/edge_bits_avx2.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <random>
#include <string>
#include <vector>

namespace facecap {
namespace {

// The decision of one pixel straight from the paper's formulas (3x3 Sobel, L1 magnitude) and the
// marker-side rule of MarkerDetectorOptions, in plain integers.
struct Decision {
  bool edge = false;
  bool marker_side = false;
};

Decision DecideByFormula(const cv::Mat& grey, int x, int y, int threshold, int side_sign,
                         int side_margin) {
  const auto at = [&](int dx, int dy) {
    return static_cast<int>(grey.at<uint8_t>(y + dy, x + dx));
  };
  const int gx = (at(1, -1) + 2 * at(1, 0) + at(1, 1)) - (at(-1, -1) + 2 * at(-1, 0) + at(-1, 1));
  const int gy = (at(-1, 1) + 2 * at(0, 1) + at(1, 1)) - (at(-1, -1) + 2 * at(0, -1) + at(1, -1));
  int binomial = 0;
  for (int dy = -1; dy <= 1; ++dy)
    for (int dx = -1; dx <= 1; ++dx)
      binomial += (2 - std::abs(dx)) * (2 - std::abs(dy)) * at(dx, dy);
  const int side = 16 * at(0, 0) - binomial;
  Decision d;
  d.edge = std::abs(gx) + std::abs(gy) >= threshold;
  d.marker_side =
      d.edge && (side_sign == 0 || (side_sign > 0 ? side > side_margin : side < -side_margin));
  return d;
}

bool Bit(const std::vector<uint64_t>& row, int i) { return (row[i >> 6] >> (i & 63)) & 1; }

// Every column, on random images of blobs and noise, for both polarities and either side, at
// several thresholds and bit offsets, up to the image's last column but one (the kernel's copied
// tail): the bits are the formula's, and no bit is set outside the columns asked for.
TEST(EdgeBitsAvx2, EqualsTheFormulasAtEveryColumn) {
  if (!EdgeBitsAvx2Available()) GTEST_SKIP() << "this machine has no AVX2";
  std::mt19937 rng(5);
  cv::Mat grey(24, 203, CV_8UC1);
  for (int y = 0; y < grey.rows; ++y)
    for (int x = 0; x < grey.cols; ++x)
      grey.at<uint8_t>(y, x) = static_cast<uint8_t>(
          std::clamp(((x / 9 + y / 7) % 3) * 90 + static_cast<int>(rng() % 41) - 20, 0, 255));
  int columns_checked = 0, edges = 0, marker_side = 0;
  for (const int side_sign : {1, -1, 0}) {
    for (const int threshold : {1, 64, 300}) {
      for (const int offset : {0, 5, 63}) {
        for (const auto& [xa, xb] : std::vector<std::pair<int, int>>{
                 {1, 202}, {7, 40}, {3, 34}, {50, 51}, {190, 202}, {201, 202}}) {
          for (int y = 1; y < grey.rows - 1; ++y) {
            std::vector<uint64_t> side_bits(8, 0), either_bits(8, 0);
            EdgeBitsRowAvx2(grey, y, xa, xb, threshold, side_sign, 32, side_bits.data(),
                            either_bits.data(), offset);
            const std::string where = "sign " + std::to_string(side_sign) + " threshold " +
                                      std::to_string(threshold) + " row " + std::to_string(y);
            for (int i = 0; i < 8 * 64; ++i) {
              const int x = xa + i - offset;
              if (x < xa || x >= xb) {
                ASSERT_FALSE(Bit(side_bits, i) || Bit(either_bits, i)) << where << " bit " << i;
                continue;
              }
              const Decision d = DecideByFormula(grey, x, y, threshold, side_sign, 32);
              ASSERT_EQ(Bit(either_bits, i), d.edge) << where << " column " << x;
              ASSERT_EQ(Bit(side_bits, i), d.marker_side) << where << " column " << x;
              ++columns_checked;
              edges += d.edge;
              marker_side += d.marker_side && side_sign != 0;
            }
          }
        }
      }
    }
  }
  EXPECT_GT(columns_checked, 10000);
  EXPECT_GT(edges, 1000) << "the images have edges to decide";
  EXPECT_GT(marker_side, 100);
  EXPECT_LT(marker_side, edges) << "the side rule drops some edges";
}

}  // namespace
}  // namespace facecap
