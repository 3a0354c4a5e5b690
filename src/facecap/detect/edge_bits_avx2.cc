#include "facecap/detect/edge_bits_avx2.h"

#include <algorithm>

#if defined(__x86_64__) && defined(__GNUC__)
#include <immintrin.h>
#define FACECAP_EDGE_BITS_AVX2 1
#endif

namespace facecap {

#ifdef FACECAP_EDGE_BITS_AVX2

bool EdgeBitsAvx2Available() {
  static const bool available = __builtin_cpu_supports("avx2");
  return available;
}

namespace {

// Sixteen bytes from p, widened to 16-bit lanes.
__attribute__((target("avx2"))) inline __m256i Load16(const uint8_t* p) {
  return _mm256_cvtepu8_epi16(_mm_loadu_si128(reinterpret_cast<const __m128i*>(p)));
}

struct Decisions16 {
  __m256i edge;         // 0xffff where |gx| + |gy| >= threshold.
  __m256i marker_side;  // ... and on the marker's side.
};

// Columns x .. x + 15 of the rows above, at and below: the same integer arithmetic as
// SobelMagnitudeRow and ThresholdRow in marker_detector.cc (all values fit 16 bits: |gx|, |gy|
// <= 1020, the side value within +-4080).
__attribute__((target("avx2"))) inline Decisions16 Decide16(const uint8_t* above,
                                                            const uint8_t* row,
                                                            const uint8_t* below, int x,
                                                            __m256i threshold_minus_one,
                                                            int side_sign, __m256i side_margin) {
  __m256i smooth[3], diff[3];
  for (int k = 0; k < 3; ++k) {
    const __m256i a = Load16(above + x - 1 + k);
    const __m256i b = Load16(row + x - 1 + k);
    const __m256i c = Load16(below + x - 1 + k);
    smooth[k] = _mm256_add_epi16(_mm256_add_epi16(a, c), _mm256_add_epi16(b, b));
    diff[k] = _mm256_sub_epi16(c, a);
  }
  const __m256i gx = _mm256_sub_epi16(smooth[2], smooth[0]);
  const __m256i gy =
      _mm256_add_epi16(_mm256_add_epi16(diff[0], diff[2]), _mm256_add_epi16(diff[1], diff[1]));
  const __m256i magnitude = _mm256_add_epi16(_mm256_abs_epi16(gx), _mm256_abs_epi16(gy));
  Decisions16 out;
  out.edge = _mm256_cmpgt_epi16(magnitude, threshold_minus_one);
  if (side_sign == 0) {
    out.marker_side = out.edge;
    return out;
  }
  const __m256i centre = _mm256_slli_epi16(Load16(row + x), 4);
  const __m256i mean16 = _mm256_add_epi16(_mm256_add_epi16(smooth[0], smooth[2]),
                                          _mm256_add_epi16(smooth[1], smooth[1]));
  const __m256i side = _mm256_sub_epi16(centre, mean16);
  const __m256i on_side =
      side_sign > 0 ? _mm256_cmpgt_epi16(side, side_margin) : _mm256_cmpgt_epi16(side_margin, side);
  out.marker_side = _mm256_and_si256(out.edge, on_side);
  return out;
}

// The sign bits of two 16-lane masks (columns 0-15, then 16-31) as 32 bits in column order.
__attribute__((target("avx2"))) inline uint32_t Bits32(__m256i low, __m256i high) {
  // packs interleaves the 128-bit halves: qwords (low 0-7, high 16-23, low 8-15, high 24-31).
  const __m256i packed = _mm256_permute4x64_epi64(_mm256_packs_epi16(low, high), 0xD8);
  return static_cast<uint32_t>(_mm256_movemask_epi8(packed));
}

// The decisions of columns x .. x + 31 (the first n of them kept) of the rows above, at and
// below, read from index `at` of those pointers, ORed into the bit rows at pixel `pos`. A function
// of its own rather than a lambda in EdgeBitsRowAvx2: a lambda does not take its enclosing
// function's target, and the vectors would cross between code compiled with and without AVX.
__attribute__((target("avx2"))) inline void OrChunk32(const uint8_t* above, const uint8_t* row,
                                                      const uint8_t* below, int at, int n,
                                                      int threshold, int side_sign, int side_margin,
                                                      uint64_t* marker_side_bits,
                                                      uint64_t* either_bits, int pos) {
  const __m256i threshold_minus_one = _mm256_set1_epi16(static_cast<int16_t>(threshold - 1));
  const __m256i margin =
      _mm256_set1_epi16(static_cast<int16_t>(side_sign >= 0 ? side_margin : -side_margin));
  const Decisions16 low = Decide16(above, row, below, at, threshold_minus_one, side_sign, margin);
  const Decisions16 high =
      Decide16(above, row, below, at + 16, threshold_minus_one, side_sign, margin);
  const uint64_t keep = n >= 32 ? 0xffffffffull : (uint64_t{1} << n) - 1;
  OrBits(marker_side_bits, pos, Bits32(low.marker_side, high.marker_side) & keep);
  if (either_bits != nullptr) OrBits(either_bits, pos, Bits32(low.edge, high.edge) & keep);
}

}  // namespace

__attribute__((target("avx2"))) void EdgeBitsRowAvx2(const cv::Mat& grey, int y, int xa, int xb,
                                                     int threshold, int side_sign, int side_margin,
                                                     uint64_t* marker_side_bits,
                                                     uint64_t* either_bits, int offset) {
  const uint8_t* above = grey.ptr<uint8_t>(y - 1);
  const uint8_t* row = grey.ptr<uint8_t>(y);
  const uint8_t* below = grey.ptr<uint8_t>(y + 1);
  int x = xa;
  // A chunk reads columns x - 1 .. x + 32.
  for (; x < xb && x + 33 <= grey.cols; x += 32) {
    OrChunk32(above, row, below, x, xb - x, threshold, side_sign, side_margin, marker_side_bits,
              either_bits, offset + (x - xa));
  }
  if (x < xb) {
    // The last columns of the image's rows (xb <= cols - 1, so fewer than 32): from copies of
    // the rows' ends, padded with zeros that only the columns beyond xb read.
    uint8_t a[64] = {}, b[64] = {}, c[64] = {};
    std::copy(above + x - 1, above + grey.cols, a);
    std::copy(row + x - 1, row + grey.cols, b);
    std::copy(below + x - 1, below + grey.cols, c);
    OrChunk32(a, b, c, 1, xb - x, threshold, side_sign, side_margin, marker_side_bits, either_bits,
              offset + (x - xa));
  }
}

#else

bool EdgeBitsAvx2Available() { return false; }

void EdgeBitsRowAvx2(const cv::Mat&, int, int, int, int, int, int, uint64_t*, uint64_t*, int) {}

#endif

}  // namespace facecap
