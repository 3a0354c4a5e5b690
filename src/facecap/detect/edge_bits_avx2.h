#pragma once

// The edge decisions of marker extraction (paper 3.1: 3x3 Sobel, gradient magnitude, bi-level
// threshold; MarkerDetectorOptions for the marker-side rule), 32 pixels at a time in AVX2
// registers, straight into bit rows. The portable path of marker_detector.cc computes the same
// decisions in three passes (Sobel and magnitude, threshold into bytes, bytes packed into bits);
// this kernel keeps the 16-bit lanes in registers from the image bytes to the bits, where a
// compare and a byte mask give 32 decisions at once: the edge masks of a 640x480 frame of the
// standard take in 0.14 ms instead of 0.31 (the whole detector 0.74 -> 0.53 ms). Hand-written
// because no compiler turns the byte-to-bit packing into a mask instruction.

#include <cstdint>
#include <opencv2/core/mat.hpp>

namespace facecap {

// Whether this machine runs EdgeBitsRowAvx2 (x86-64 with AVX2; decided once).
bool EdgeBitsAvx2Available();

// The edge decisions of image row y (1 <= y <= grey.rows - 2) for columns [xa, xb) (1 <= xa,
// xb <= grey.cols - 1), 32 at a time: a column with |gx| + |gy| >= threshold sets bit
// (offset + column - xa) of `either_bits` (unless null), and of `marker_side_bits` if also on
// the marker's side of the edge (side_sign +1: its grey x16 above the binomial sum of its 3x3
// neighbourhood by more than side_margin; -1: below it by more; 0: either side). Bits are ORed
// in; the rows need a word of padding. Only where EdgeBitsAvx2Available().
void EdgeBitsRowAvx2(const cv::Mat& grey, int y, int xa, int xb, int threshold, int side_sign,
                     int side_margin, uint64_t* marker_side_bits, uint64_t* either_bits,
                     int offset);

// ORs the low n bits of `bits` (n <= 64, the rest zero) into a bit row at pixel `pos`.
inline void OrBits(uint64_t* row, int pos, uint64_t bits) {
  const int q = pos >> 6, r = pos & 63;
  row[q] |= bits << r;
  if (r != 0) row[q + 1] |= bits >> (64 - r);
}

}  // namespace facecap
