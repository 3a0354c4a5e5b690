#include "facecap/detect/marker_detector.h"

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstring>
#include <limits>
#include <numeric>
#include <opencv2/imgproc.hpp>
#include <span>
#include <string>

#include "facecap/detect/bilinear_grey.h"
#include "facecap/detect/edge_bits_avx2.h"
#include "facecap/detect/faint_detections.h"
#include "facecap/detect/marker_cores.h"
#include "facecap/detect/measured_regions.h"
#include "facecap/detect/rim_ellipse_fit.h"
#include "facecap/util/error.h"

namespace facecap {
namespace {

// A half-open rectangle [x0, x1) x [y0, y1) in image coordinates.
struct PixelRect {
  int x0 = 0, y0 = 0, x1 = 0, y1 = 0;
  int width() const { return x1 - x0; }
  int height() const { return y1 - y0; }
  bool empty() const { return x1 <= x0 || y1 <= y0; }
};

PixelRect Clip(const PixelRect& rect, int image_width, int image_height) {
  return {std::max(rect.x0, 0), std::max(rect.y0, 0), std::min(rect.x1, image_width),
          std::min(rect.y1, image_height)};
}

PixelRect BoundingRect(const PixelRect& a, const PixelRect& b) {
  return {std::min(a.x0, b.x0), std::min(a.y0, b.y0), std::max(a.x1, b.x1), std::max(a.y1, b.y1)};
}

// Whether a and b share a pixel, or would when both are grown by `gap` pixels.
bool Overlap(const PixelRect& a, const PixelRect& b, int gap = 0) {
  return a.x0 < b.x1 + gap && b.x0 < a.x1 + gap && a.y0 < b.y1 + gap && b.y0 < a.y1 + gap;
}

// A run of foreground (or background) pixels [x0, x1) in one row, columns relative to the rect.
struct Run {
  int32_t x0;
  int32_t x1;
};

// The grey sums of a hole enclosed by edges of either side (FillEnclosedByEitherSide): inside
// it, and beside its runs, with how many of those are marker-side edges.
struct HoleSums {
  int64_t inside = 0, beside = 0;
  int inside_count = 0, beside_count = 0, beside_marker_side = 0;
};

// A background run of a hole: its index, its row in the rect and its hole's HoleSums.
struct HoleRun {
  int run = 0, row = 0, slot = 0;
};

// A labelled region of the filled mask.
struct Component {
  int area = 0;
  PixelRect bbox;     // Image coordinates.
  int64_t key = 0;    // y * width + x of its first pixel in raster order: names it in any rect.
  int first_run = 0;  // Index of its first filled run; Scratch::next_run links the rest.
  int last_run = 0;
  bool cut_by_rect = false;  // Touches a side of the examined rect that lies inside the image.
  // Rings around a background region larger than max_area_px: whole, the region is too large.
  bool encloses_large_hole = false;
};

constexpr int kMaxMagnitude = 2040;  // |gx| + |gy| of the 3x3 Sobel on 8-bit grey.
// Grey levels between the background and the disc's plateau below which a pixel's coverage by
// the disc cannot be told from noise: such a pixel weighs nothing in the centroid.
constexpr double kMinCoverageStep = 4;

// The root of i, which then points at it directly. Paths stay short: a run asks for the roots
// of the few runs above it, and a window for those of its few neighbours; compressing the whole
// path cost more than it saved in the labelling's passes.
int FindRoot(int* parent, int i) {
  int root = i;
  while (parent[root] != root) root = parent[root];
  parent[i] = root;
  return root;
}

// Joins the sets of a and b and returns their root: the smaller index, so that labels follow
// raster order deterministically.
int Unite(int* parent, int a, int b) {
  a = FindRoot(parent, a);
  b = FindRoot(parent, b);
  parent[std::max(a, b)] = std::min(a, b);
  return std::min(a, b);
}

// Masks are bit rows: pixel i of a row is bit (i & 63) of word (i >> 6), bits past the row's
// end zero. A 3x3 dilation or erosion is then a few word operations per 64 pixels, and a
// window's masks fit in a handful of words a row. Every row has at least one word of padding
// beyond its last pixel, so that 64 bits can be read from any pixel of it.
int RowWords(int pixels) { return pixels / 64 + 2; }

uint64_t LowBits(int n) { return n >= 64 ? ~uint64_t{0} : (uint64_t{1} << n) - 1; }

// Clears the bits of row[0, words) at and after pixel n.
void ClearTail(uint64_t* row, int words, int n) {
  const int q = n >> 6;
  if (q >= words) return;
  row[q] &= LowBits(n & 63);
  for (int k = q + 1; k < words; ++k) row[k] = 0;
}

// The 64 pixels from `pos` on.
uint64_t Read64(const uint64_t* row, int pos) {
  const int q = pos >> 6, r = pos & 63;
  return r == 0 ? row[q] : (row[q] >> r) | (row[q + 1] << (64 - r));
}

void SetBits(uint64_t* row, int x0, int x1) {
  for (int x = x0; x < x1;) {
    const int q = x >> 6, r = x & 63, n = std::min(64 - r, x1 - x);
    row[q] |= LowBits(n) << r;
    x += n;
  }
}

// ORs n bytes of 0 or 1 (readable up to the next multiple of 8) into a bit row from pixel `pos`.
void OrPackedBytes(const uint8_t* bytes, int n, uint64_t* row, int pos) {
  for (int i = 0; i < n; i += 8) {
    uint64_t eight;
    std::memcpy(&eight, bytes + i, 8);
    // Byte k (0 or 1) lands on bit 56 + k of the product: the eight bytes become one.
    OrBits(row, pos + i, ((eight * 0x0102040810204080ull) >> 56) & LowBits(std::min(8, n - i)));
  }
}

}  // namespace

void MarkerDetectorOptions::Check() const {
  auto fail = [](const std::string& field, const std::string& what) {
    return BadInput("marker detector options: field '" + field + "'", what,
                    "see facecap detect --help for the valid ranges");
  };
  if (gradient_threshold < 1 || gradient_threshold > kMaxMagnitude)
    throw fail("gradient_threshold",
               "must be in [1, 2040] (got " + std::to_string(gradient_threshold) + ")");
  if (!(automatic_factor > 0) || !std::isfinite(automatic_factor))
    throw fail("automatic_factor", "must be > 0");
  if (automatic_min_threshold < 1 || automatic_max_threshold > kMaxMagnitude ||
      automatic_min_threshold > automatic_max_threshold)
    throw fail("automatic_min_threshold",
               "need 1 <= automatic_min_threshold <= automatic_max_threshold <= 2040");
  if (min_area_px < 1) throw fail("min_area_px", "must be >= 1");
  if (max_area_px < min_area_px) throw fail("max_area_px", "must be >= min_area_px");
  if (centroid_grow_px < 0 || centroid_grow_px > 8)
    throw fail("centroid_grow_px", "must be in [0, 8]");
  if (background_ring_px < 1 || background_ring_px > 8)
    throw fail("background_ring_px", "must be in [1, 8]");
  if (!(weight_floor >= 0 && weight_floor < weight_saturation && weight_saturation <= 1))
    throw fail("weight_floor", "need 0 <= weight_floor < weight_saturation <= 1");
  if (!(marker_side_margin >= 0 && marker_side_margin <= 255))
    throw fail("marker_side_margin", "must be in [0, 255]");
  if (!std::isfinite(min_contrast)) throw fail("min_contrast", "must be finite");
  if (!(faint_grey >= 0 && faint_grey <= 255)) throw fail("faint_grey", "must be in [0, 255]");
  if (!(weak_contrast >= 0) || !std::isfinite(weak_contrast))
    throw fail("weak_contrast", "must be finite and >= 0 (0: off)");
  if (min_centre_grey < 0 || min_centre_grey > 255)
    throw fail("min_centre_grey", "must be in [0, 255]");
  if (max_centre_grey < 0 || max_centre_grey > 255)
    throw fail("max_centre_grey", "must be in [0, 255]");
  if (!(min_roundness >= 0 && min_roundness <= 1)) throw fail("min_roundness", "must be in [0, 1]");
  if (max_candidates < 1) throw fail("max_candidates", "must be >= 1");
  if (split_min_depth < 0 || split_min_depth > 255)
    throw fail("split_min_depth", "must be in [0, 255] (0: regions are not split)");
  if (!(split_below_roundness >= 0 && split_below_roundness <= 1))
    throw fail("split_below_roundness", "must be in [0, 1]");
  if (!(window_full_frame_share >= 0)) throw fail("window_full_frame_share", "must be >= 0");
}

struct MarkerDetector::Scratch {
  cv::Mat grey;  // The grey conversion of a colour input.

  // Bit rows of the three masks, each over its own rect: edges over rect + 2, dilated over
  // rect + 1, closed over rect (the closing of a pixel depends on the edges within 2 pixels of
  // it). All three with `stride` words a row.
  std::vector<uint64_t> edge, dilated, closed;
  // With marker-side edges and no closing: the edges of either side over rect, whose enclosed
  // background regions may be filled too (FillEnclosedByEitherSide).
  std::vector<uint64_t> either;
  int stride = 0;
  std::vector<int16_t> smooth, diff;  // One row of the separable Sobel.
  std::vector<uint16_t> magnitude;    // One row of |gx| + |gy|.
  std::vector<int16_t> side;          // One row of 16 I - (3x3 binomial sum of I), see below.
  std::vector<uint8_t> edge_bytes;    // One row of edge decisions, a byte each.
  std::vector<uint64_t> or_row;
  std::vector<uint32_t> histogram;

  // Runs and their regions. FindHoles's arrays (fg_ and bg_) only grow: their counts are the
  // row-begin arrays' last entries.
  std::vector<Run> fg_runs, bg_runs, filled_runs;
  std::vector<int> fg_row_begin, bg_row_begin, filled_row_begin;
  std::vector<int> bg_parent, bg_area, fg_parent, run_component;
  // Per filled run: its row in the rect, and the next run of its component (-1: the last).
  std::vector<int> run_row, next_run;
  std::vector<uint8_t> bg_sides, bg_hole;
  std::vector<int> fg_to_filled, bg_sole_component;
  std::vector<int> hole_slot;
  std::vector<HoleSums> hole_sums;
  std::vector<HoleRun> hole_runs;
  std::vector<Component> components;

  // The background ring's pixels around a measured region: offsets from the region's box centre
  // and grey levels, an array each, so that their residuals are computed several at a time; the
  // residuals in the ring's order, and reordered for their median (MeasureRegion).
  std::vector<int> ring_u, ring_v, ring_value;
  std::vector<double> ring_residuals, residuals;
  std::vector<int> bins;
  // One row of a patch: its pixels' offsets, grey levels and centroid weights (MeasureRegion).
  std::vector<double> weight_u, weight_grey, weights;
  // Bit masks over a measured region's patch (MeasureComponent).
  std::vector<uint64_t> mask_region, mask_self, mask_other, mask_grown, mask_outer, mask_near_other,
      mask_tmp;
  std::vector<CorePixel> core_pixels;
  MarkerCoresScratch marker_cores;
  // Window mode: what every region measured in this call holds, by key.
  MeasuredRegions measured_regions;
};

namespace {

// A function compiled twice, for AVX2 and for the baseline instruction set, the one to run chosen
// when the program loads (x86-64 with GCC's function multiversioning; elsewhere once, as usual).
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
#define FACECAP_ALSO_FOR_AVX2 __attribute__((target_clones("avx2", "default")))
#else
#define FACECAP_ALSO_FOR_AVX2
#endif

// The gradient magnitudes |gx| + |gy| (s.magnitude) and side values (s.side, see below) of image
// row y, columns [xa, xb). Requires 1 <= y <= height - 2 and 1 <= xa <= xb <= width - 1. The
// separable Sobel (vertical smoothing and difference, then horizontal) in 16-bit integers, in
// loops the compiler vectorises. Where the image row allows, the loops run on to a multiple of 16
// columns, so that short rows need no scalar tail; returns the number of magnitudes computed
// (>= xb - xa, those beyond are of the columns after). The portable path of the edge decisions
// (EdgeBitsRowAvx2 makes them where the machine has AVX2) and the automatic threshold's
// histogram. Also compiled for AVX2: the wider registers halve its time, as OpenCV's own kernels
// choose theirs.
FACECAP_ALSO_FOR_AVX2 int SobelMagnitudeRow(const cv::Mat& grey, int y, int xa, int xb,
                                            MarkerDetector::Scratch& s) {
  const int rounded = (xb - xa + 15) / 16 * 16;
  const int n = xa + rounded + 1 <= grey.cols ? rounded : xb - xa;
  const uint8_t* r0 = grey.ptr<uint8_t>(y - 1) + xa - 1;
  const uint8_t* r1 = grey.ptr<uint8_t>(y) + xa - 1;
  const uint8_t* r2 = grey.ptr<uint8_t>(y + 1) + xa - 1;
  int16_t* smooth = s.smooth.data();
  int16_t* diff = s.diff.data();
  for (int i = 0; i < n + 2; ++i) {
    smooth[i] = static_cast<int16_t>(r0[i] + 2 * r1[i] + r2[i]);
    diff[i] = static_cast<int16_t>(r2[i] - r0[i]);
  }
  uint16_t* magnitude = s.magnitude.data();
  int16_t* side = s.side.data();
  for (int i = 0; i < n; ++i) {
    // Which side of an edge the pixel lies on: its grey minus the binomial-weighted mean of its
    // 3x3 neighbourhood (a negative Laplacian), x16. Positive on the bright side.
    side[i] =
        static_cast<int16_t>(16 * r1[i + 1] - (smooth[i] + 2 * smooth[i + 1] + smooth[i + 2]));
    const int16_t gx = static_cast<int16_t>(smooth[i + 2] - smooth[i]);
    const int16_t gy = static_cast<int16_t>(diff[i] + 2 * diff[i + 1] + diff[i + 2]);
    const int16_t ax = gx < 0 ? static_cast<int16_t>(-gx) : gx;
    const int16_t ay = gy < 0 ? static_cast<int16_t>(-gy) : gy;
    magnitude[i] = static_cast<uint16_t>(ax + ay);
  }
  return n;
}

// Edge decisions of a row: the magnitude at least `threshold` and, when `side_sign` is +1 (bright
// markers) or -1 (dark), the pixel on the marker's side of the edge by more than `side_margin`
// (in the x16 units of Scratch::side); 0: either side. Compiled like SobelMagnitudeRow.
FACECAP_ALSO_FOR_AVX2 void ThresholdRow(const uint16_t* magnitude, const int16_t* side, int n,
                                        int threshold, int side_sign, int side_margin,
                                        uint8_t* out) {
  const uint16_t t = static_cast<uint16_t>(threshold);
  if (side_sign == 0) {
    for (int i = 0; i < n; ++i) out[i] = magnitude[i] >= t ? 1 : 0;
  } else if (side_sign > 0) {
    for (int i = 0; i < n; ++i) out[i] = (magnitude[i] >= t) & (side[i] > side_margin) ? 1 : 0;
  } else {
    for (int i = 0; i < n; ++i) out[i] = (magnitude[i] >= t) & (side[i] < -side_margin) ? 1 : 0;
  }
}

void EnsureRowBuffers(MarkerDetector::Scratch& s, int width) {
  if (static_cast<int>(s.smooth.size()) < width + 48) {
    s.smooth.resize(width + 48);
    s.diff.resize(width + 48);
    s.magnitude.resize(width + 48);
    s.side.resize(width + 48);
    s.edge_bytes.resize(width + 48);
  }
  if (static_cast<int>(s.or_row.size()) < RowWords(width)) s.or_row.resize(RowWords(width));
}

// Median-based automatic threshold over the interior pixels of `rects` (see
// GradientThresholdMode::kAutomatic).
int AutomaticThreshold(const cv::Mat& grey, const std::vector<PixelRect>& rects,
                       const MarkerDetectorOptions& options, MarkerDetector::Scratch& s) {
  s.histogram.assign(kMaxMagnitude + 1, 0);
  EnsureRowBuffers(s, grey.cols);
  uint64_t count = 0;
  for (const PixelRect& rect : rects) {
    const int xa = std::max(rect.x0, 1), xb = std::min(rect.x1, grey.cols - 1);
    if (xb <= xa) continue;
    for (int y = std::max(rect.y0, 1); y < std::min(rect.y1, grey.rows - 1); ++y) {
      SobelMagnitudeRow(grey, y, xa, xb, s);
      for (int i = 0; i < xb - xa; ++i) ++s.histogram[s.magnitude[i]];
      count += xb - xa;
    }
  }
  if (count == 0) return options.automatic_min_threshold;
  uint64_t seen = 0;
  int median = 0;
  for (; median <= kMaxMagnitude; ++median) {
    seen += s.histogram[median];
    if (2 * seen >= count) break;
  }
  const int threshold = static_cast<int>(std::lround(options.automatic_factor * median));
  return std::clamp(threshold, options.automatic_min_threshold, options.automatic_max_threshold);
}

// The closed edge mask over `rect`, in s.closed (bit rows of rect.width() pixels, s.stride words
// apart). Exactly the full-image result restricted to `rect`: edges are computed over rect + 2
// from the real image around it, the image's outermost pixels have no gradient (no edge), and
// pixels outside the image take no part in the closing (ignored by the dilation and by the
// erosion). One pass per row fuses the Sobel, the threshold and the packing into bits
// (EdgeBitsRowAvx2, else the portable passes).
void ClosedEdgeMask(const cv::Mat& grey, const PixelRect& rect, int threshold, bool close_gaps,
                    int side_sign, int side_margin, MarkerDetector::Scratch& s) {
  const int width = grey.cols, height = grey.rows;
  const int w = rect.width(), h = rect.height();
  const int margin = close_gaps ? 2 : 0;
  const int ew = w + 2 * margin, eh = h + 2 * margin;
  const int ex0 = rect.x0 - margin, ey0 = rect.y0 - margin;
  const int stride = RowWords(ew);
  s.stride = stride;
  EnsureRowBuffers(s, ew);
  std::vector<uint64_t>& edge_rows = close_gaps ? s.edge : s.closed;
  edge_rows.assign(static_cast<size_t>(stride) * eh, 0);
  const bool either = side_sign != 0 && !close_gaps;
  s.either.assign(either ? static_cast<size_t>(stride) * eh : 0, 0);
  // Edges where the Sobel is defined: 1 <= x <= width - 2, 1 <= y <= height - 2. The AVX2
  // kernel where the machine has it, else the portable passes.
  const int xa = std::max(ex0, 1), xb = std::min(ex0 + ew, width - 1);
  const bool avx2 = EdgeBitsAvx2Available();
  for (int y = std::max(ey0, 1); y < std::min(ey0 + eh, height - 1) && xb > xa; ++y) {
    uint64_t* marker_side_row = edge_rows.data() + static_cast<size_t>(y - ey0) * stride;
    uint64_t* either_row =
        either ? s.either.data() + static_cast<size_t>(y - ey0) * stride : nullptr;
    if (avx2) {
      EdgeBitsRowAvx2(grey, y, xa, xb, threshold, side_sign, side_margin, marker_side_row,
                      either_row, xa - ex0);
      continue;
    }
    const int computed = SobelMagnitudeRow(grey, y, xa, xb, s);
    uint8_t* bytes = s.edge_bytes.data();
    ThresholdRow(s.magnitude.data(), s.side.data(), computed, threshold, side_sign, side_margin,
                 bytes);
    OrPackedBytes(bytes, xb - xa, marker_side_row, xa - ex0);
    if (either) {
      ThresholdRow(s.magnitude.data(), s.side.data(), computed, threshold, 0, 0, bytes);
      OrPackedBytes(bytes, xb - xa, either_row, xa - ex0);
    }
  }
  if (!close_gaps) return;

  // Dilation over rect + 1 (pixel i of a dilated row is pixel i + 1 of an edge row, with its
  // neighbours i and i + 2): out-of-image edges are 0 already; out-of-image results are set to
  // 1, the neutral value of the erosion that follows.
  const int dw = w + 2, dh = h + 2, dx0 = rect.x0 - 1, dy0 = rect.y0 - 1;
  s.dilated.resize(static_cast<size_t>(stride) * dh);
  uint64_t* column_or = s.or_row.data();
  for (int j = 0; j < dh; ++j) {
    uint64_t* out = s.dilated.data() + static_cast<size_t>(j) * stride;
    const int y = dy0 + j;
    if (y < 0 || y >= height) {
      std::fill(out, out + stride, ~uint64_t{0});
      ClearTail(out, stride, dw);
      continue;
    }
    const uint64_t* e0 = s.edge.data() + static_cast<size_t>(j) * stride;
    const uint64_t* e1 = e0 + stride;
    const uint64_t* e2 = e1 + stride;
    for (int q = 0; q < stride; ++q) column_or[q] = e0[q] | e1[q] | e2[q];
    for (int q = 0; q + 1 < stride; ++q) {
      const uint64_t a = column_or[q], b = column_or[q + 1];
      out[q] = a | (a >> 1 | b << 63) | (a >> 2 | b << 62);
    }
    out[stride - 1] = 0;
    ClearTail(out, stride, dw);
    if (dx0 < 0) out[0] |= 1;
    if (dx0 + dw > width) out[(dw - 1) >> 6] |= uint64_t{1} << ((dw - 1) & 63);
  }
  // Erosion over rect.
  s.closed.resize(static_cast<size_t>(stride) * h);
  for (int j = 0; j < h; ++j) {
    const uint64_t* d0 = s.dilated.data() + static_cast<size_t>(j) * stride;
    const uint64_t* d1 = d0 + stride;
    const uint64_t* d2 = d1 + stride;
    uint64_t* out = s.closed.data() + static_cast<size_t>(j) * stride;
    for (int q = 0; q < stride; ++q) column_or[q] = d0[q] & d1[q] & d2[q];
    for (int q = 0; q + 1 < stride; ++q) {
      const uint64_t a = column_or[q], b = column_or[q + 1];
      out[q] = a & (a >> 1 | b << 63) & (a >> 2 | b << 62);
    }
    out[stride - 1] = 0;
    ClearTail(out, stride, w);
  }
}

// Grows `values` (never shrinks it) so that it holds at least `count` elements. The run
// passes below write through raw pointers and keep their counts in the row-begin arrays; the
// vectors' sizes are only capacities.
template <typename T>
T* EnsureSize(std::vector<T>& values, size_t count) {
  if (values.size() < count) values.resize(std::max(count, 2 * values.size()));
  return values.data();
}

// The holes of a bit-row mask over `rect` (s.stride words a row): its background runs
// (s.bg_runs, s.bg_row_begin), their regions (4-connected; s.bg_parent, each run's root, and at
// the root s.bg_area and s.bg_sides) and whether each run lies in a hole (s.bg_hole), a
// region that touches no side of the rect lying inside the image and holds at most max_area_px
// pixels; also the mask's own runs (s.fg_runs, s.fg_row_begin). The counts are the row-begin
// arrays' last entries. Run-length throughout: the work grows with the number of runs, not of
// pixels.
void FindHoles(const std::vector<uint64_t>& mask, const PixelRect& rect, int image_width,
               int image_height, int max_area_px, MarkerDetector::Scratch& s) {
  const int w = rect.width(), h = rect.height();
  const int words = (w + 63) >> 6;
  const bool left_inside = rect.x0 > 0, right_inside = rect.x1 < image_width;
  const bool top_inside = rect.y0 > 0, bottom_inside = rect.y1 < image_height;

  // The runs of each row: a run starts or ends where a bit differs from the one before it (the
  // set bits of row ^ (row << 1)); the background runs are the gaps before, between and after
  // the foreground runs (n + 1 per row, some empty: an empty run is a region of its own, of no
  // area).
  s.fg_row_begin.resize(h + 1);
  s.bg_row_begin.resize(h + 1);
  int* fg_row_begin = s.fg_row_begin.data();
  int* bg_row_begin = s.bg_row_begin.data();
  // A row holds at most row_capacity runs of either kind, and never more foreground runs than
  // background ones; the arrays grow only when a row might not fit (a check per row, not a call).
  const int row_capacity = w / 2 + 2;
  int fg_count = 0, bg_count = 0;
  Run* fg = s.fg_runs.data();
  Run* bg = s.bg_runs.data();
  int capacity = static_cast<int>(std::min(s.fg_runs.size(), s.bg_runs.size()));
  for (int j = 0; j < h; ++j) {
    if (bg_count + row_capacity > capacity) [[unlikely]] {
      fg = EnsureSize(s.fg_runs, bg_count + row_capacity);
      bg = EnsureSize(s.bg_runs, bg_count + row_capacity);
      capacity = static_cast<int>(std::min(s.fg_runs.size(), s.bg_runs.size()));
    }
    fg_row_begin[j] = fg_count;
    bg_row_begin[j] = bg_count;
    const uint64_t* row = mask.data() + static_cast<size_t>(j) * s.stride;
    uint64_t carry = 0;  // The last bit of the word before.
    int start = 0, gap_start = 0;
    bool inside = false;
    for (int q = 0; q < words; ++q) {
      const uint64_t word = row[q];
      uint64_t transitions = word ^ ((word << 1) | carry);
      carry = word >> 63;
      while (transitions != 0) {
        const int x = q * 64 + std::countr_zero(transitions);
        transitions &= transitions - 1;
        if (inside) {
          fg[fg_count++] = {start, x};
          gap_start = x;
        } else {
          bg[bg_count++] = {gap_start, x};
          start = x;
        }
        inside = !inside;
      }
    }
    if (inside) {
      fg[fg_count++] = {start, w};
      gap_start = w;
    }
    bg[bg_count++] = {gap_start, w};
  }
  fg_row_begin[h] = fg_count;
  bg_row_begin[h] = bg_count;
  int* parent = EnsureSize(s.bg_parent, bg_count);
  int* area = EnsureSize(s.bg_area, bg_count);
  // Per region, at its root: bit 0, it touches a side of the rect that lies inside the image;
  // bit 1, any side of the rect.
  uint8_t* sides = EnsureSize(s.bg_sides, bg_count);

  // Overlapping runs of consecutive rows join, a region's area and sides gathering at its root
  // (the smaller index: labels follow raster order, and a run's parent never follows it). A
  // run's first overlap above gives it its region; the runs above that it overlaps further are
  // the next ones, up to its end. The last run of a row ends at the row's end, so that the scans
  // above stop within the row.
  const auto sides_of = [&](const Run& run, bool top_or_bottom, bool first_or_last_row) {
    const bool first = run.x0 == 0, last = run.x1 == w;
    return static_cast<uint8_t>((top_or_bottom | (first & left_inside) | (last & right_inside)) |
                                (first_or_last_row | first | last) << 1);
  };
  for (int b = bg_row_begin[0]; b < bg_row_begin[1]; ++b) {
    parent[b] = b;
    area[b] = bg[b].x1 - bg[b].x0;
    sides[b] = sides_of(bg[b], top_inside, true);
  }
  for (int j = 1; j < h; ++j) {
    const bool last_row = j == h - 1;
    const bool row_touches = last_row && bottom_inside;
    int a = bg_row_begin[j - 1];
    for (int b = bg_row_begin[j]; b < bg_row_begin[j + 1]; ++b) {
      const Run rb = bg[b];
      const uint8_t run_sides = sides_of(rb, row_touches, last_row);
      const int length = rb.x1 - rb.x0;
      if (length > 0) {
        while (bg[a].x1 <= rb.x0) ++a;
        if (bg[a].x0 < rb.x1) {
          int root = FindRoot(parent, a);
          area[root] += length;
          sides[root] |= run_sides;
          while (bg[a].x1 < rb.x1 && bg[a + 1].x0 < rb.x1) {
            const int other = FindRoot(parent, ++a);
            if (other == root) continue;
            const int low = std::min(root, other), high = std::max(root, other);
            parent[high] = low;
            area[low] += area[high];
            sides[low] |= sides[high];
            root = low;
          }
          parent[b] = root;
          continue;
        }
      }
      parent[b] = b;  // Empty, or under a foreground run: a region of its own so far.
      area[b] = length;
      sides[b] = run_sides;
    }
  }
  // Every run points at its root from here on: later passes read s.bg_parent directly. A run's
  // parent precedes it, and already points at its root.
  uint8_t* hole = EnsureSize(s.bg_hole, bg_count);
  for (int k = 0; k < bg_count; ++k) {
    const int root = parent[parent[k]];
    parent[k] = root;
    hole[k] = bg[k].x1 > bg[k].x0 && (sides[root] & 1) == 0 && area[root] <= max_area_px;
  }
}

// Interiors of rings whose marker-side half is broken (NOTES.md 3.1-3.2, interior fill). Marker-
// side edges keep the inner half of a marker's ring; where noise or blur breaks that half (a
// pixel darker than its 3x3 mean inside the ring's band), the interior leaks through the gap
// into the skin and is not filled, and the region is left as arcs of the ring: a stress take's
// forehead marker split into two arcs 2 px either side of its centre. The whole ring (edges of
// either side) stays closed there. So the background regions that the edges of either side
// enclose join the marker-side mask as well, where they look like a marker's interior: brighter
// (bright markers; darker for dark ones) than the edge pixels beside them in their rows, and with
// at least half of those pixels marker-side edges. The eye's or the mouth's dark inside, and the
// skin between a marker and a lid or a lip, fail one test or the other.
void FillEnclosedByEitherSide(const cv::Mat& grey, const PixelRect& rect, int image_width,
                              int image_height, int max_area_px, int side_sign,
                              MarkerDetector::Scratch& s) {
  if (s.either.empty()) return;
  FindHoles(s.either, rect, image_width, image_height, max_area_px, s);
  const int w = rect.width(), h = rect.height();
  // Per hole: grey sums inside and of the pixels beside its runs, their counts, and how many of
  // those are marker-side edges; gathered from its runs (s.hole_runs) in one pass over the
  // rows, then tested.
  s.hole_slot.assign(s.bg_row_begin[h], -1);  // Per root: its entry in s.hole_sums.
  s.hole_sums.clear();
  s.hole_runs.clear();
  for (int j = 0; j < h; ++j) {
    const uint8_t* pixels = grey.ptr<uint8_t>(rect.y0 + j) + rect.x0;
    const uint64_t* marker_side = s.closed.data() + static_cast<size_t>(j) * s.stride;
    for (int k = s.bg_row_begin[j]; k < s.bg_row_begin[j + 1]; ++k) {
      if (!s.bg_hole[k]) continue;
      const Run& run = s.bg_runs[k];
      int& slot = s.hole_slot[s.bg_parent[k]];
      if (slot < 0) {
        slot = static_cast<int>(s.hole_sums.size());
        s.hole_sums.emplace_back();
      }
      s.hole_runs.push_back({k, j, slot});
      HoleSums& sums = s.hole_sums[slot];
      int64_t sum = 0;
      for (int x = run.x0; x < run.x1; ++x) sum += pixels[x];
      sums.inside += sum;
      sums.inside_count += run.x1 - run.x0;
      for (const int x : {run.x0 - 1, run.x1}) {
        if (x < 0 || x >= w) continue;  // The image's side: nothing beside the run there.
        sums.beside += pixels[x];
        ++sums.beside_count;
        sums.beside_marker_side += static_cast<int>((marker_side[x >> 6] >> (x & 63)) & 1);
      }
    }
  }
  for (const HoleRun& hole_run : s.hole_runs) {
    const HoleSums& sums = s.hole_sums[hole_run.slot];
    const int beside = sums.beside_count;
    if (beside == 0 || 2 * sums.beside_marker_side < beside) continue;
    // sign x (mean inside - mean beside) > 0, in integers.
    const int64_t lift = sums.inside * beside - sums.beside * sums.inside_count;
    if (side_sign * lift > 0) {
      const Run& run = s.bg_runs[hole_run.run];
      SetBits(s.closed.data() + static_cast<size_t>(hole_run.row) * s.stride, run.x0, run.x1);
    }
  }
}

// Interior fill and labelling over `rect`, from s.closed: the interiors enclosed by edges of
// either side (FillEnclosedByEitherSide), then the holes of the mask, are the interiors of
// closed rings and join the foreground; the foreground is then labelled (8-connected).
void FillAndLabel(const cv::Mat& grey, const PixelRect& rect, int image_width, int image_height,
                  int max_area_px, int side_sign, MarkerDetector::Scratch& s) {
  FillEnclosedByEitherSide(grey, rect, image_width, image_height, max_area_px, side_sign, s);
  FindHoles(s.closed, rect, image_width, image_height, max_area_px, s);
  const int w = rect.width(), h = rect.height();
  const bool left_inside = rect.x0 > 0, right_inside = rect.x1 < image_width;
  const bool top_inside = rect.y0 > 0, bottom_inside = rect.y1 < image_height;

  // Filled runs: foreground runs joined across the holes between them.
  s.filled_runs.clear();
  s.filled_row_begin.resize(h + 1);
  s.fg_to_filled.resize(s.fg_row_begin[h]);
  for (int j = 0; j < h; ++j) {
    s.filled_row_begin[j] = static_cast<int>(s.filled_runs.size());
    int start = -1, end = -1;
    const int fg_begin = s.fg_row_begin[j], n = s.fg_row_begin[j + 1] - fg_begin;
    const int bg_begin = s.bg_row_begin[j];
    for (int k = 0; k <= n; ++k) {
      const Run& gap = s.bg_runs[bg_begin + k];
      if (gap.x1 > gap.x0) {
        if (s.bg_hole[bg_begin + k]) {
          if (start < 0) start = gap.x0;
          end = gap.x1;
        } else if (start >= 0) {
          s.filled_runs.push_back({start, end});
          start = -1;
        }
      }
      if (k < n) {
        const Run& run = s.fg_runs[fg_begin + k];
        if (start < 0) start = run.x0;
        end = run.x1;
        s.fg_to_filled[fg_begin + k] = static_cast<int>(s.filled_runs.size());
      }
    }
    if (start >= 0) s.filled_runs.push_back({start, end});
  }
  s.filled_row_begin[h] = static_cast<int>(s.filled_runs.size());

  const int run_count = static_cast<int>(s.filled_runs.size());
  s.fg_parent.resize(run_count);
  for (int i = 0; i < run_count; ++i) s.fg_parent[i] = i;
  // 8-connected: runs of consecutive rows join where they overlap or touch diagonally. A run's
  // first such run above gives it its region directly; the next ones above, up to its end, join
  // theirs to it.
  const Run* filled = s.filled_runs.data();
  int* parent = s.fg_parent.data();
  for (int j = 1; j < h; ++j) {
    int a = s.filled_row_begin[j - 1];
    const int a_end = s.filled_row_begin[j];
    for (int b = s.filled_row_begin[j]; b < s.filled_row_begin[j + 1]; ++b) {
      const Run rb = filled[b];
      while (a < a_end && filled[a].x1 < rb.x0) ++a;
      if (a == a_end) break;
      if (filled[a].x0 > rb.x1) continue;
      int root = FindRoot(parent, a);
      while (a + 1 < a_end && filled[a + 1].x0 <= rb.x1) root = Unite(parent, root, ++a);
      parent[b] = root;
    }
  }

  // A region's root is its first run in raster order (the smaller root wins every union), so
  // that its component is numbered when the scan reaches it.
  s.components.clear();
  s.run_component.resize(run_count);
  s.run_row.resize(run_count);
  s.next_run.resize(run_count);
  for (int j = 0; j < h; ++j) {
    const int y = rect.y0 + j;
    for (int k = s.filled_row_begin[j]; k < s.filled_row_begin[j + 1]; ++k) {
      const Run& run = s.filled_runs[k];
      // A run's parent precedes it and already points at its root (set so in this loop).
      const int root = parent[k] = parent[parent[k]];
      int c;
      if (root == k) {
        c = static_cast<int>(s.components.size());
        Component component;
        component.bbox = {rect.x0 + run.x0, y, rect.x0 + run.x1, y + 1};
        component.key = static_cast<int64_t>(y) * image_width + rect.x0 + run.x0;
        component.first_run = k;
        component.last_run = k;
        s.components.push_back(component);
      } else {
        c = s.run_component[root];
        s.next_run[s.components[c].last_run] = k;
        s.components[c].last_run = k;
      }
      s.run_component[k] = c;
      s.run_row[k] = j;
      s.next_run[k] = -1;
      Component& component = s.components[c];
      component.area += run.x1 - run.x0;
      component.bbox.x0 = std::min(component.bbox.x0, rect.x0 + run.x0);
      component.bbox.x1 = std::max(component.bbox.x1, rect.x0 + run.x1);
      component.bbox.y1 = y + 1;
      if ((j == 0 && top_inside) || (j == h - 1 && bottom_inside) || (run.x0 == 0 && left_inside) ||
          (run.x1 == w && right_inside))
        component.cut_by_rect = true;
    }
  }

  // A background region enclosed in the rect, too large to fill, with one region on its left
  // and right in every row, lies inside that region's ring: whole, that region is too large.
  constexpr int kNone = -1, kSeveral = -2;
  const int bg_count = s.bg_row_begin[h];
  s.bg_sole_component.assign(bg_count, kNone);
  for (int j = 0; j < h; ++j) {
    const int fg_begin = s.fg_row_begin[j], n = s.fg_row_begin[j + 1] - fg_begin;
    for (int k = 1; k < n; ++k) {  // Gaps between two foreground runs only.
      const int b = s.bg_row_begin[j] + k;
      if (s.bg_hole[b] || s.bg_runs[b].x1 <= s.bg_runs[b].x0) continue;
      const int root = s.bg_parent[b];
      if ((s.bg_sides[root] & 2) != 0 || s.bg_area[root] <= max_area_px) continue;
      for (const int f : {fg_begin + k - 1, fg_begin + k}) {
        const int c = s.run_component[s.fg_to_filled[f]];
        int& sole = s.bg_sole_component[root];
        if (sole == kNone) {
          sole = c;
        } else if (sole != c) {
          sole = kSeveral;
        }
      }
    }
  }
  for (int k = 0; k < bg_count; ++k) {
    const int c = s.bg_sole_component[k];
    if (c >= 0) s.components[c].encloses_large_hole = true;
  }
}

// How far beyond a region the measurement looks: the grown region, the background ring and one
// pixel to see the neighbours of ring pixels.
int MeasureMargin(const MarkerDetectorOptions& options) {
  return options.centroid_grow_px + options.background_ring_px + 1;
}

// Whether the measurement of `component` sees only pixels examined exactly within `rect`.
bool MeasurableWithin(const Component& component, const PixelRect& rect, int image_width,
                      int image_height, int margin) {
  if (component.cut_by_rect) return false;
  const PixelRect& b = component.bbox;
  return (b.x0 - margin >= rect.x0 || rect.x0 == 0) && (b.y0 - margin >= rect.y0 || rect.y0 == 0) &&
         (b.x1 + margin <= rect.x1 || rect.x1 == image_width) &&
         (b.y1 + margin <= rect.y1 || rect.y1 == image_height);
}

// A background plane a + b u + c v.
struct Plane {
  double a = 0, b = 0, c = 0;
};

// The sums of the normal equations of a least-squares plane through ring pixels. Integers: the
// pixels' offsets and grey levels are, so the sums are exact, and the plane without a few
// outliers is the sums of all less theirs.
struct PlaneSums {
  int64_t n = 0, su = 0, sv = 0, suu = 0, suv = 0, svv = 0, si = 0, sui = 0, svi = 0;

  // Adds (weight 1) or removes (weight -1) a pixel.
  void Add(int u, int v, int value, int weight) {
    n += weight;
    su += weight * u;
    sv += weight * v;
    suu += weight * u * u;
    suv += weight * u * v;
    svv += weight * v * v;
    si += weight * value;
    sui += weight * u * value;
    svi += weight * v * value;
  }

  // The plane; the constant mean where the pixels are too few or too one-sided for a plane.
  Plane Solve() const {
    if (n < 1) return {};
    const double n = this->n, su = this->su, sv = this->sv, suu = this->suu, suv = this->suv,
                 svv = this->svv, si = this->si, sui = this->sui, svi = this->svi;
    // Normal equations [n su sv; su suu suv; sv suv svv] [a b c]^T = [si sui svi]^T by Cramer's
    // rule.
    const double det =
        n * (suu * svv - suv * suv) - su * (su * svv - suv * sv) + sv * (su * suv - suu * sv);
    if (n < 6 || std::abs(det) <= 1e-6 * n * n * n) return {si / n, 0, 0};
    return {
        (si * (suu * svv - suv * suv) - su * (sui * svv - suv * svi) +
         sv * (sui * suv - suu * svi)) /
            det,
        (n * (sui * svv - suv * svi) - si * (su * svv - suv * sv) + sv * (su * svi - sui * sv)) /
            det,
        (n * (suu * svi - sui * suv) - su * (su * svi - sui * sv) + si * (su * suv - suu * sv)) /
            det};
  }
};

// The element at index size / 2 of `values` (>= 0, not empty) in ascending order; reorders them.
// A counting pass over bins a quarter grey level wide finds the bin that holds it, and only that
// bin's few values are selected among: a third of std::nth_element's time on a ring of 100-200
// residuals.
double MiddleElement(std::vector<double>& values, std::vector<int>& bins) {
  constexpr double kBinsPerGrey = 4;
  constexpr int kBins = 256;  // The last holds everything from 64 grey levels on.
  const auto bin_of = [](double value) {
    return value < (kBins - 1) / kBinsPerGrey ? static_cast<int>(kBinsPerGrey * value) : kBins - 1;
  };
  bins.assign(kBins, 0);
  for (const double value : values) ++bins[bin_of(value)];
  int rank = static_cast<int>(values.size() / 2), bin = 0;
  for (; rank >= bins[bin]; ++bin) rank -= bins[bin];
  const auto end = std::partition(values.begin(), values.end(),
                                  [&](double value) { return bin_of(value) == bin; });
  std::nth_element(values.begin(), values.begin() + rank, end);
  return values[rank];
}

// The 3x3 dilation of a bit mask over a patch of pw x ph pixels, ms words a row; pixels beyond
// the patch count as 0. `column_or` holds ms words.
void Dilate(const uint64_t* source, uint64_t* target, int ms, int pw, int ph, uint64_t* column_or) {
  if (ms == 2) {  // The patch fits one word a row (pw <= 64): nearly every marker.
    const uint64_t tail = LowBits(pw);
    for (int j = 0; j < ph; ++j) {
      uint64_t a = source[2 * j];
      if (j > 0) a |= source[2 * j - 2];
      if (j + 1 < ph) a |= source[2 * j + 2];
      target[2 * j] = (a | a << 1 | a >> 1) & tail;
      target[2 * j + 1] = 0;
    }
    return;
  }
  for (int j = 0; j < ph; ++j) {
    const uint64_t* r1 = source + static_cast<size_t>(j) * ms;
    for (int q = 0; q < ms; ++q) column_or[q] = r1[q];
    if (j > 0)
      for (int q = 0; q < ms; ++q) column_or[q] |= r1[q - ms];
    if (j + 1 < ph)
      for (int q = 0; q < ms; ++q) column_or[q] |= r1[q + ms];
    uint64_t* out = target + static_cast<size_t>(j) * ms;
    uint64_t previous = 0;
    for (int q = 0; q + 1 < ms; ++q) {
      const uint64_t a = column_or[q], next = column_or[q + 1];
      out[q] = a | (a << 1 | previous >> 63) | (a >> 1 | next << 63);
      previous = a;
    }
    out[ms - 1] = 0;
    ClearTail(out, ms, pw);
  }
}

// A measured patch: where it lies in the image, its size in pixels and in words a row.
struct Patch {
  PixelRect rect;
  int ms = 0;
  size_t size() const { return static_cast<size_t>(ms) * rect.height(); }
};

// The centroid's weight of each of n pixels of a row (MeasureRegion): its coverage by the disc,
// (grey - background) / (plateau - background) in the marker's direction, minus floor_share and
// clipped to [0, cap]; 0 where the step from the background to the plateau is under
// kMinCoverageStep. A loop of its own, without branches, so that the compiler computes several
// weights (and their divisions) at a time; compiled like SobelMagnitudeRow.
FACECAP_ALSO_FOR_AVX2 void CoverageWeights(const double* u, const double* grey, int n, double sign,
                                           double row_plane, double plane_b, double plateau,
                                           double floor_share, double cap, double* weights) {
  for (int k = 0; k < n; ++k) {
    const double background = sign * (row_plane + plane_b * u[k]);
    const double step = plateau - background;
    const double weight = std::clamp((sign * grey[k] - background) / step - floor_share, 0.0, cap);
    weights[k] = step < kMinCoverageStep ? 0.0 : weight;
  }
}

// The residuals |value - plane| of n ring pixels (MeasureRegion), and the largest of them. The
// residuals in a loop of their own, without branches, that the compiler runs on several pixels
// at a time (the same values in any width), the largest over four running maxima (the same
// maximum in any order); compiled like SobelMagnitudeRow.
FACECAP_ALSO_FOR_AVX2 double RingResiduals(const int* u, const int* v, const int* value, int n,
                                           double plane_a, double plane_b, double plane_c,
                                           double* residuals) {
  for (int k = 0; k < n; ++k)
    residuals[k] = std::abs(value[k] - (plane_a + plane_b * u[k] + plane_c * v[k]));
  std::array<double, 4> largest = {0, 0, 0, 0};
  int k = 0;
  for (; k + 4 <= n; k += 4) {
    for (int i = 0; i < 4; ++i) largest[i] = std::max(largest[i], residuals[k + i]);
  }
  for (; k < n; ++k) largest[0] = std::max(largest[0], residuals[k]);
  return std::max(std::max(largest[0], largest[1]), std::max(largest[2], largest[3]));
}

// Sub-pixel measurement of one region (see MarkerDetectorOptions) whose pixels are set in
// s.mask_self over `patch`, s.mask_other holding the closed edges of everything else; false when
// it fails a check.
bool MeasureRegion(const cv::Mat& grey, const Patch& patch_mask, const PixelRect& bbox, int area,
                   const MarkerDetectorOptions& options, MarkerDetector::Scratch& s,
                   MarkerDetection& detection, double* peak_contrast = nullptr) {
  const int grow = options.centroid_grow_px, ring = options.background_ring_px;
  const PixelRect& patch = patch_mask.rect;
  const int pw = patch.width(), ph = patch.height(), ms = patch_mask.ms;
  const size_t size = patch_mask.size();
  const uint64_t* self = s.mask_self.data();
  const uint64_t* other = s.mask_other.data();
  const auto dilate = [&](const uint64_t* source, uint64_t* target) {
    Dilate(source, target, ms, pw, ph, s.or_row.data());
  };
  std::memcpy(s.mask_grown.data(), self, size * sizeof(uint64_t));
  for (int k = 0; k < grow; ++k) {
    dilate(s.mask_grown.data(), s.mask_tmp.data());
    std::swap(s.mask_grown, s.mask_tmp);
  }
  std::memcpy(s.mask_outer.data(), s.mask_grown.data(), size * sizeof(uint64_t));
  for (int k = 0; k < ring; ++k) {
    dilate(s.mask_outer.data(), s.mask_tmp.data());
    std::swap(s.mask_outer, s.mask_tmp);
  }
  dilate(other, s.mask_near_other.data());
  const uint64_t* grown = s.mask_grown.data();
  const uint64_t* outer = s.mask_outer.data();
  const uint64_t* near_other = s.mask_near_other.data();

  // Coordinates relative to a pixel at the region's box centre keep the sums small and the
  // normal equations well conditioned; integers, so that the sums are exact.
  const int ox = (bbox.x0 + bbox.x1 - 1) / 2;
  const int oy = (bbox.y0 + bbox.y1 - 1) / 2;

  // Background plane a + b u + c v over the ring: the pixels of the outer growth beyond the
  // grown region, away from other edges. Least squares, then once more without the ring pixels
  // that lie far from the first plane (a dark eye or mouth, or a neighbour's blur, in part of the
  // ring would tilt the plane and shift the centroid towards it).
  // At most every pixel of the patch is a ring pixel: written through pointers, counted apart.
  const size_t patch_pixels = static_cast<size_t>(pw) * ph;
  int* ring_u = EnsureSize(s.ring_u, patch_pixels);
  int* ring_v = EnsureSize(s.ring_v, patch_pixels);
  int* ring_value = EnsureSize(s.ring_value, patch_pixels);
  int ring_count = 0;
  // The sums in u of each row first, then their share of the sums in v: fewer products per
  // pixel, the same integers.
  PlaneSums sums;
  for (int j = 0; j < ph; ++j) {
    const uint8_t* pixels = grey.ptr<uint8_t>(patch.y0 + j) + patch.x0;
    const size_t row = static_cast<size_t>(j) * ms;
    const int v = patch.y0 + j - oy;
    int64_t n = 0, su = 0, suu = 0, si = 0, sui = 0;
    for (int q = 0; q < ms - 1; ++q) {
      uint64_t bits = outer[row + q] & ~grown[row + q] & ~near_other[row + q];
      while (bits != 0) {
        const int i = q * 64 + std::countr_zero(bits);
        bits &= bits - 1;
        const int u = patch.x0 + i - ox, value = pixels[i];
        ring_u[ring_count] = u;
        ring_v[ring_count] = v;
        ring_value[ring_count++] = value;
        ++n;
        su += u;
        suu += u * u;
        si += value;
        sui += u * value;
      }
    }
    sums.n += n;
    sums.su += su;
    sums.sv += n * v;
    sums.suu += suu;
    sums.suv += su * v;
    sums.svv += n * v * v;
    sums.si += si;
    sums.sui += sui;
    sums.svi += si * v;
  }
  if (ring_count == 0) return false;
  const Plane first = sums.Solve();
  double* ring_residuals = EnsureSize(s.ring_residuals, ring_count);
  const double largest = RingResiduals(ring_u, ring_v, ring_value, ring_count, first.a, first.b,
                                       first.c, ring_residuals);
  // A ring pixel is dropped when its residual exceeds max(3 sigma, 3), sigma = 1.4826 x the
  // median absolute residual (that of Gaussian noise). Most rings drop none: the largest
  // residual is within the limit when it is at most 3, or when 3 x 1.4826 x x reaches it for
  // the median x, which holds when it does for at least the upper half of the residuals (the
  // product grows with x). Then the plane is the first, and the median is not needed.
  constexpr double kMadToLimit = 3.0 * 1.4826;
  bool may_drop = largest > 3.0;
  if (may_drop) {
    int reaching = 0;
    for (int k = 0; k < ring_count; ++k) reaching += kMadToLimit * ring_residuals[k] >= largest;
    may_drop = reaching < ring_count - ring_count / 2;
  }
  Plane plane = first;
  if (may_drop) {
    // Each residual twice: in the ring's order for the test, and reordered by the median.
    s.residuals.assign(ring_residuals, ring_residuals + ring_count);
    const double limit = std::max(kMadToLimit * MiddleElement(s.residuals, s.bins), 3.0);
    for (int k = 0; k < ring_count; ++k)
      if (ring_residuals[k] > limit) sums.Add(ring_u[k], ring_v[k], ring_value[k], -1);
    plane = sums.Solve();
  }
  const double plane_a = plane.a, plane_b = plane.b, plane_c = plane.c;

  // Intensity-weighted centroid over the grown region, background removed (paper 3.2). A
  // pixel's weight follows the share of it the disc covers: its contrast over the step from the
  // background there up to the disc's plateau (the region's brightest grey), from weight_floor
  // to weight_saturation and constant above. Within that band the blurred rim places the disc's
  // edge to a fraction of a pixel. Dividing by the local step matters where the skin around the
  // marker darkens towards one side (the shadow under a lip): raw contrast made the rim on the
  // dark side weigh more and moved the centroid towards it by up to 0.4 px. Above the band all
  // of the disc weighs the same, so that shading across it does not pull the centroid. Below it,
  // skin a little brighter than the fitted background (a lit lip or eyelid beside the marker,
  // inside the grown region) weighs nothing.
  const double sign = options.polarity == MarkerPolarity::kBright ? 1.0 : -1.0;
  double plateau = -256;
  for (int j = 0; j < ph; ++j) {
    const uint8_t* pixels = grey.ptr<uint8_t>(patch.y0 + j) + patch.x0;
    const size_t row = static_cast<size_t>(j) * ms;
    for (int q = 0; q < ms - 1; ++q) {
      uint64_t bits = self[row + q];
      while (bits != 0) {
        const int i = q * 64 + std::countr_zero(bits);
        bits &= bits - 1;
        plateau = std::max(plateau, sign * pixels[i]);
      }
    }
  }
  const double floor_share = options.weight_floor;
  const double cap = options.weight_saturation - floor_share;
  double w_sum = 0, wu = 0, wv = 0, wuu = 0, wuv = 0, wvv = 0;
  for (int j = 0; j < ph; ++j) {
    const uint8_t* pixels = grey.ptr<uint8_t>(patch.y0 + j) + patch.x0;
    const size_t row = static_cast<size_t>(j) * ms;
    const double v = patch.y0 + j - oy;
    const double row_plane = plane_a + plane_c * v;
    // The row's pixels, their weights in one vectorised pass (CoverageWeights), then the row's
    // sums, and its share of the moments in v: fewer products per pixel.
    int count = 0;
    for (int q = 0; q < ms - 1; ++q) {
      uint64_t bits = grown[row + q] & ~other[row + q];
      while (bits != 0) {
        const int i = q * 64 + std::countr_zero(bits);
        bits &= bits - 1;
        s.weight_u[count] = patch.x0 + i - ox;
        s.weight_grey[count++] = pixels[i];
      }
    }
    CoverageWeights(s.weight_u.data(), s.weight_grey.data(), count, sign, row_plane, plane_b,
                    plateau, floor_share, cap, s.weights.data());
    double row_w = 0, row_wu = 0, row_wuu = 0;
    for (int k = 0; k < count; ++k) {
      const double weight = s.weights[k], u = s.weight_u[k];
      row_w += weight;
      row_wu += weight * u;
      row_wuu += weight * u * u;
    }
    w_sum += row_w;
    wu += row_wu;
    wuu += row_wuu;
    wv += row_w * v;
    wuv += row_wu * v;
    wvv += row_w * v * v;
  }
  if (!(w_sum > 0)) return false;
  const double cu = wu / w_sum, cv = wv / w_sum;
  detection.x_px = ox + cu;
  detection.y_px = oy + cv;
  if (detection.x_px < patch.x0 || detection.x_px > patch.x1 - 1 || detection.y_px < patch.y0 ||
      detection.y_px > patch.y1 - 1)
    return false;
  if (peak_contrast != nullptr)
    *peak_contrast = plateau - sign * (plane_a + plane_b * cu + plane_c * cv);

  const double centre_grey = BilinearGrey(grey, detection.x_px, detection.y_px);
  detection.contrast = sign * (centre_grey - (plane_a + plane_b * cu + plane_c * cv));
  detection.grey = centre_grey;
  if (detection.contrast < options.min_contrast) return false;
  if (IsFaintAndWeak(detection, options)) return false;
  if (options.polarity == MarkerPolarity::kBright && centre_grey < options.min_centre_grey)
    return false;
  if (options.polarity == MarkerPolarity::kDark && centre_grey > options.max_centre_grey)
    return false;

  const double cuu = wuu / w_sum - cu * cu, cvv = wvv / w_sum - cv * cv;
  const double cuv = wuv / w_sum - cu * cv;
  const double half_trace = 0.5 * (cuu + cvv);
  const double root = std::sqrt(std::max(0.0, 0.25 * (cuu - cvv) * (cuu - cvv) + cuv * cuv));
  const double lambda_max = half_trace + root, lambda_min = half_trace - root;
  detection.roundness = lambda_max > 0 ? std::sqrt(std::max(0.0, lambda_min) / lambda_max) : 0;
  if (detection.roundness < options.min_roundness) return false;
  if (options.rim_fit)
    FitRimEllipseCentre(grey, {detection.x_px, detection.y_px, cuu, cuv, cvv}, options.polarity,
                        &detection.x_px, &detection.y_px);

  detection.area_px = area;
  detection.touches_image_border =
      bbox.x0 <= 1 || bbox.y0 <= 1 || bbox.x1 >= grey.cols - 1 || bbox.y1 >= grey.rows - 1;
  return true;
}

// Sets s.mask_self to the pixels of `core` (indices into s.core_pixels) grown by one pixel
// within the region of s.mask_region; returns its area and its box.
int CoreRegion(const std::vector<int>& core, const Patch& patch_mask, MarkerDetector::Scratch& s,
               PixelRect* bbox) {
  const PixelRect& patch = patch_mask.rect;
  const int ms = patch_mask.ms;
  std::fill(s.mask_tmp.begin(), s.mask_tmp.begin() + patch_mask.size(), 0);
  for (const int i : core) {
    const CorePixel& p = s.core_pixels[i];
    s.mask_tmp[static_cast<size_t>(p.y - patch.y0) * ms + (p.x - patch.x0) / 64] |=
        uint64_t{1} << ((p.x - patch.x0) % 64);
  }
  Dilate(s.mask_tmp.data(), s.mask_self.data(), ms, patch.width(), patch.height(), s.or_row.data());
  int area = 0;
  *bbox = {patch.x1, patch.y1, patch.x0, patch.y0};
  for (int j = 0; j < patch.height(); ++j) {
    for (int q = 0; q < ms; ++q) {
      const size_t at = static_cast<size_t>(j) * ms + q;
      uint64_t& bits = s.mask_self[at];
      bits &= s.mask_region[at];
      if (bits == 0) continue;
      area += std::popcount(bits);
      bbox->x0 = std::min(bbox->x0, patch.x0 + q * 64 + std::countr_zero(bits));
      bbox->x1 = std::max(bbox->x1, patch.x0 + q * 64 + 64 - std::countl_zero(bits));
      bbox->y0 = std::min(bbox->y0, patch.y0 + j);
      bbox->y1 = std::max(bbox->y1, patch.y0 + j + 1);
    }
  }
  return area;
}

// Measures one candidate component, appending what it holds to `detections`: itself, as one
// marker; or, where it fails as a whole or is less round than split_below_roundness, and holds
// the cores of several markers (marker_cores.h), each core's marker (itself where none of them
// passes but it did). Reads s.closed over `rect` (which holds the component and its margin)
// and the component's filled runs.
void MeasureComponent(const cv::Mat& grey, const PixelRect& rect, const Component& component,
                      const MarkerDetectorOptions& options, MarkerDetector::Scratch& s,
                      std::vector<MarkerDetection>& detections) {
  const int margin = MeasureMargin(options);
  const PixelRect patch = {
      std::max(component.bbox.x0 - margin, rect.x0), std::max(component.bbox.y0 - margin, rect.y0),
      std::min(component.bbox.x1 + margin, rect.x1), std::min(component.bbox.y1 + margin, rect.y1)};
  const int pw = patch.width(), ph = patch.height();
  // Bit masks over the patch (ms words a row): the region, the closed edges of anything else,
  // the region grown by `grow` and by `grow + ring` (dilations by the 3x3 square: chessboard
  // distance), and the 3x3 neighbourhood of the other edges. Pixels beyond the patch count as 0.
  const Patch patch_mask = {patch, RowWords(pw)};
  const int ms = patch_mask.ms;
  const size_t size = patch_mask.size();
  for (std::vector<uint64_t>* mask : {&s.mask_region, &s.mask_self, &s.mask_other, &s.mask_grown,
                                      &s.mask_outer, &s.mask_near_other, &s.mask_tmp})
    mask->resize(size);
  EnsureRowBuffers(s, pw);
  if (static_cast<int>(s.weights.size()) < pw) {
    for (std::vector<double>* row : {&s.weight_u, &s.weight_grey, &s.weights}) row->resize(pw);
  }
  uint64_t* region = s.mask_region.data();
  uint64_t* other = s.mask_other.data();
  std::fill(region, region + size, 0);
  const int from = patch.x0 - rect.x0;
  for (int j = 0; j < ph; ++j) {
    const uint64_t* closed =
        s.closed.data() + static_cast<size_t>(patch.y0 + j - rect.y0) * s.stride;
    uint64_t* row = other + static_cast<size_t>(j) * ms;
    for (int q = 0; q < ms - 1; ++q) row[q] = q * 64 < pw ? Read64(closed, from + q * 64) : 0;
    row[ms - 1] = 0;
    ClearTail(row, ms, pw);
  }
  for (int k = component.first_run; k >= 0; k = s.next_run[k]) {
    const Run& run = s.filled_runs[k];
    SetBits(region + static_cast<size_t>(rect.y0 + s.run_row[k] - patch.y0) * ms,
            rect.x0 + run.x0 - patch.x0, rect.x0 + run.x1 - patch.x0);
  }
  for (int y = component.bbox.y0; y < component.bbox.y1; ++y) {
    const uint64_t* region_row = region + static_cast<size_t>(y - patch.y0) * ms;
    uint64_t* other_row = other + static_cast<size_t>(y - patch.y0) * ms;
    for (int q = 0; q < ms; ++q) other_row[q] &= ~region_row[q];
  }

  MarkerDetection detection;
  std::copy(region, region + size, s.mask_self.begin());
  double peak_contrast = 0;
  const bool whole = MeasureRegion(grey, patch_mask, component.bbox, component.area, options, s,
                                   detection, &peak_contrast);
  if (whole &&
      (options.split_min_depth == 0 || detection.roundness >= options.split_below_roundness)) {
    detections.push_back(detection);
    return;
  }
  // Two cores that each stand 2 x split_min_depth above the region's faintest pixel and pass
  // the contrast check need a peak this far above the background: below it the split is not
  // tried (it cost a fifth of the time on the standard take's images, for lit skin).
  if (options.split_min_depth == 0 ||
      peak_contrast < options.min_contrast + 2 * options.split_min_depth) {
    if (whole) detections.push_back(detection);
    return;
  }
  s.core_pixels.clear();
  const bool bright = options.polarity == MarkerPolarity::kBright;
  for (int k = component.first_run; k >= 0; k = s.next_run[k]) {
    const Run& run = s.filled_runs[k];
    const int y = rect.y0 + s.run_row[k];
    const uint8_t* pixels = grey.ptr<uint8_t>(y);
    for (int x = rect.x0 + run.x0; x < rect.x0 + run.x1; ++x)
      s.core_pixels.push_back({x, y, bright ? pixels[x] : 255 - pixels[x]});
  }
  const std::vector<std::vector<int>> cores =
      MarkerCores(s.core_pixels, options.split_min_depth, s.marker_cores);
  if (cores.size() < 2) {
    if (whole) detections.push_back(detection);
    return;
  }
  const size_t before = detections.size();
  for (const std::vector<int>& core : cores) {
    PixelRect bbox;
    const int area = CoreRegion(core, patch_mask, s, &bbox);
    MarkerDetection core_detection;
    if (area >= options.min_area_px &&
        MeasureRegion(grey, patch_mask, bbox, area, options, s, core_detection))
      detections.push_back(core_detection);
  }
  if (whole && detections.size() == before) detections.push_back(detection);
}

const cv::Mat& GreyOf(const cv::Mat& image, MarkerDetector::Scratch& s,
                      MarkerDetectionResult& result) {
  if (image.empty())
    throw BadInput("marker detection: image", "the image is empty",
                   "check that the frame was read (file exists, video not at its end)");
  if (image.depth() != CV_8U)
    throw BadInput("marker detection: image",
                   "pixel depth " + std::to_string(image.depth()) + " is not 8-bit",
                   "convert the frame to 8-bit grey (or BGR) first");
  if (image.channels() == 1) return image;
  if (image.channels() != 3 && image.channels() != 4)
    throw BadInput("marker detection: image",
                   std::to_string(image.channels()) + " channels (expected 1, 3 or 4)",
                   "give a grey or BGR image");
  cv::cvtColor(image, s.grey, image.channels() == 3 ? cv::COLOR_BGR2GRAY : cv::COLOR_BGRA2GRAY);
  result.converted_from_colour = true;
  result.warnings.push_back("the image had " + std::to_string(image.channels()) +
                            " channels: markers were detected on its grey conversion");
  return s.grey;
}

void NoteCap(const MarkerDetectorOptions& options, MarkerDetectionResult& result) {
  result.candidates_capped = true;
  result.warnings.push_back("more than max_candidates = " + std::to_string(options.max_candidates) +
                            " candidate regions (" + std::to_string(result.components) +
                            " regions labelled): the rest were not measured; the image looks "
                            "like noise, or the gradient threshold is too low");
}

int EdgeSideSign(const MarkerDetectorOptions& options) {
  if (!options.marker_side_edges) return 0;
  return options.polarity == MarkerPolarity::kBright ? 1 : -1;
}

// marker_side_margin in the x16 units of the side values.
int EdgeSideMargin(const MarkerDetectorOptions& options) {
  return static_cast<int>(std::lround(16 * options.marker_side_margin));
}

// Whether the detection's centroid lies inside the window's disc.
bool Holds(const SearchWindow& window, const MarkerDetection& detection) {
  const double dx = detection.x_px - window.x_px, dy = detection.y_px - window.y_px;
  return dx * dx + dy * dy <= window.radius_px * window.radius_px;
}

// Whether a region's box, grown by `reach`, comes within the window's disc (see DetectInWindows).
bool Reaches(const PixelRect& b, int reach, const SearchWindow& window) {
  const double dx = std::max({b.x0 - reach - window.x_px, 0.0, window.x_px - (b.x1 - 1 + reach)});
  const double dy = std::max({b.y0 - reach - window.y_px, 0.0, window.y_px - (b.y1 - 1 + reach)});
  return dx * dx + dy * dy <= window.radius_px * window.radius_px;
}

// Windows sorted by the rows of their centres: the windows that a region's box can reach are
// among those whose centres' rows come within the largest radius of its rows, found by a binary
// search instead of testing every window (the tracking stage's windows make one cluster of 40-60
// over the face, and its rects 300-500 regions).
class WindowsByRows {
 public:
  WindowsByRows(const std::vector<SearchWindow>& windows, const std::vector<int>& indices,
                int reach)
      : windows_(windows), reach_(reach) {
    order_ = indices;
    std::sort(order_.begin(), order_.end(),
              [&](int a, int b) { return windows[a].y_px < windows[b].y_px; });
    for (const int w : order_) {
      rows_.push_back(windows[w].y_px);
      max_radius_ = std::max(max_radius_, windows[w].radius_px);
    }
  }

  // Whether the box, grown by `reach`, comes within one of the windows' discs.
  bool Reached(const PixelRect& b) const {
    const double top = b.y0 - reach_ - max_radius_, bottom = b.y1 - 1 + reach_ + max_radius_;
    for (size_t k = std::lower_bound(rows_.begin(), rows_.end(), top) - rows_.begin();
         k < rows_.size() && rows_[k] <= bottom; ++k) {
      if (Reaches(b, reach_, windows_[order_[k]])) return true;
    }
    return false;
  }

  // Calls on_window(w) for each window w whose disc holds the detection's centre.
  template <typename OnWindow>
  void ForEachHolding(const MarkerDetection& detection, const OnWindow& on_window) const {
    for (size_t k = std::lower_bound(rows_.begin(), rows_.end(), detection.y_px - max_radius_) -
                    rows_.begin();
         k < rows_.size() && rows_[k] <= detection.y_px + max_radius_; ++k) {
      if (Holds(windows_[order_[k]], detection)) on_window(order_[k]);
    }
  }

 private:
  const std::vector<SearchWindow>& windows_;
  int reach_;
  std::vector<int> order_;
  std::vector<double> rows_;  // windows_[order_[k]].y_px, ascending.
  double max_radius_ = 0;
};

bool SortedByRows(const MarkerDetection& a, const MarkerDetection& b) {
  if (a.y_px != b.y_px) return a.y_px < b.y_px;
  return a.x_px < b.x_px;
}

// Each window's list of result.detections nearest its centre first (ties: the lower index).
void SortNearestFirst(const std::vector<SearchWindow>& windows, MarkerDetectionResult& result) {
  for (size_t w = 0; w < windows.size(); ++w) {
    auto& list = result.window_detections[w];
    const SearchWindow& window = windows[w];
    auto distance2 = [&](int d) {
      const double dx = result.detections[d].x_px - window.x_px;
      const double dy = result.detections[d].y_px - window.y_px;
      return dx * dx + dy * dy;
    };
    std::sort(list.begin(), list.end(), [&](int a, int b) {
      const double da = distance2(a), db = distance2(b);
      return da != db ? da < db : a < b;
    });
  }
}

// Labels the whole of `grey` and measures the candidates whose box `wanted` holds, appending
// their detections to result.detections in the order of the regions' first pixels.
template <typename Wanted>
void MeasureWholeImage(const cv::Mat& grey, const MarkerDetectorOptions& options,
                       MarkerDetector::Scratch& s, MarkerDetectionResult& result,
                       const Wanted& wanted) {
  const PixelRect whole = {0, 0, grey.cols, grey.rows};
  result.gradient_threshold = options.threshold_mode == GradientThresholdMode::kFixed
                                  ? options.gradient_threshold
                                  : AutomaticThreshold(grey, {whole}, options, s);
  ClosedEdgeMask(grey, whole, result.gradient_threshold, options.close_gaps, EdgeSideSign(options),
                 EdgeSideMargin(options), s);
  FillAndLabel(grey, whole, grey.cols, grey.rows, options.max_area_px, EdgeSideSign(options), s);
  result.components = static_cast<int>(s.components.size());
  for (const Component& component : s.components) {
    if (component.area < options.min_area_px || component.area > options.max_area_px ||
        component.encloses_large_hole || !wanted(component.bbox))
      continue;
    if (result.candidates == options.max_candidates) {
      NoteCap(options, result);
      break;
    }
    ++result.candidates;
    MeasureComponent(grey, whole, component, options, s, result.detections);
  }
}

}  // namespace

MarkerDetector::MarkerDetector(MarkerDetectorOptions options)
    : options_(options), scratch_(std::make_unique<Scratch>()) {
  options_.Check();
}
MarkerDetector::~MarkerDetector() = default;
MarkerDetector::MarkerDetector(MarkerDetector&&) noexcept = default;
MarkerDetector& MarkerDetector::operator=(MarkerDetector&&) noexcept = default;

MarkerDetectionResult MarkerDetector::Detect(const cv::Mat& image) {
  MarkerDetectionResult result;
  const cv::Mat& grey = GreyOf(image, *scratch_, result);
  MeasureWholeImage(grey, options_, *scratch_, result, [](const PixelRect&) { return true; });
  std::sort(result.detections.begin(), result.detections.end(), SortedByRows);
  return result;
}

MarkerDetectionResult MarkerDetector::DetectInWindows(const cv::Mat& image,
                                                      const std::vector<SearchWindow>& windows) {
  Scratch& s = *scratch_;
  MarkerDetectionResult result;
  const cv::Mat& grey = GreyOf(image, s, result);
  const int width = grey.cols, height = grey.rows;
  const int margin = MeasureMargin(options_);
  // A region cut by a window's rect is followed in rects grown by kGrowStep on the cut sides, up
  // to max_growth beyond the first rect; a region longer than that is not reported.
  constexpr int kGrowStep = 8;
  const int max_growth =
      2 * static_cast<int>(std::ceil(std::sqrt(static_cast<double>(options_.max_area_px))));

  // A window examines its disc's square grown by `reach`: a region's centroid is a weighted
  // mean of its grown pixels, and the rim fit moves it by at most kMaxRimShiftPx, so only a
  // region whose box so grown reaches the disc can hold a detection inside it, and every such
  // region (but one curling round the disc without coming within `reach` of it, which no marker
  // does) has a pixel in there.
  const int reach = options_.centroid_grow_px +
                    (options_.rim_fit ? static_cast<int>(std::ceil(kMaxRimShiftPx)) : 0);
  std::vector<PixelRect> first_rects(windows.size());
  for (size_t w = 0; w < windows.size(); ++w) {
    const SearchWindow& window = windows[w];
    if (!std::isfinite(window.x_px) || !std::isfinite(window.y_px) ||
        !std::isfinite(window.radius_px) || !(window.radius_px > 0) || window.radius_px > 1e5)
      throw BadInput("marker detection: search window " + std::to_string(w),
                     "centre must be finite and radius in (0, 1e5] (got centre " +
                         std::to_string(window.x_px) + ", " + std::to_string(window.y_px) +
                         ", radius " + std::to_string(window.radius_px) + ")",
                     "check the predicted positions");
    const int x0 = static_cast<int>(std::floor(std::max(window.x_px - window.radius_px, -1e6)));
    const int x1 = static_cast<int>(std::floor(std::min(window.x_px + window.radius_px, 1e6))) + 1;
    const int y0 = static_cast<int>(std::floor(std::max(window.y_px - window.radius_px, -1e6)));
    const int y1 = static_cast<int>(std::floor(std::min(window.y_px + window.radius_px, 1e6))) + 1;
    first_rects[w] = {x0 - reach, y0 - reach, x1 + reach, y1 + reach};
  }
  if (options_.threshold_mode == GradientThresholdMode::kFixed) {
    result.gradient_threshold = options_.gradient_threshold;
  } else {
    std::vector<PixelRect> clipped;
    for (const PixelRect& rect : first_rects) clipped.push_back(Clip(rect, width, height));
    result.gradient_threshold = AutomaticThreshold(grey, clipped, options_, s);
  }

  struct Found {
    int64_t key;
    int window;
    MarkerDetection detection;
  };
  std::vector<Found> found;
  // A region holds at most max_area_px detections (one per pixel, at the very most).
  const int64_t detections_per_key = options_.max_area_px + 1;
  s.measured_regions.Clear();
  // Windows whose squares overlap, or come within kGrowStep of each other, are examined together
  // in the bounding rect of their squares: a face's markers lie a window apart, and labelling
  // each window on its own labelled their neighbours again, and grew around them.
  const int count = static_cast<int>(windows.size());
  std::vector<int> cluster_of(count);
  for (int w = 0; w < count; ++w) cluster_of[w] = w;
  std::vector<int> by_x(count);
  for (int w = 0; w < count; ++w) by_x[w] = w;
  std::sort(by_x.begin(), by_x.end(),
            [&](int a, int b) { return first_rects[a].x0 < first_rects[b].x0; });
  for (int i = 0; i < count; ++i) {
    for (int j = i + 1; j < count; ++j) {
      if (first_rects[by_x[j]].x0 >= first_rects[by_x[i]].x1 + kGrowStep) break;
      if (Overlap(first_rects[by_x[i]], first_rects[by_x[j]], kGrowStep)) {
        Unite(cluster_of.data(), by_x[i], by_x[j]);
      }
    }
  }
  std::vector<std::vector<int>> members(count);
  for (int w = 0; w < count; ++w) members[FindRoot(cluster_of.data(), w)].push_back(w);
  std::vector<PixelRect> cluster_bounds(count);
  double covered = 0;
  for (int c = 0; c < count; ++c) {
    if (members[c].empty()) continue;
    cluster_bounds[c] = first_rects[members[c].front()];
    for (const int w : members[c])
      cluster_bounds[c] = BoundingRect(cluster_bounds[c], first_rects[w]);
    const PixelRect clipped = Clip(cluster_bounds[c], width, height);
    if (!clipped.empty()) covered += static_cast<double>(clipped.width()) * clipped.height();
  }
  // Where the clusters' rects cover more than window_full_frame_share of the image, the whole
  // image is examined instead: the same detections at less cost (a region's measurement does not
  // depend on where the examined pixels end, once it is whole within them).
  const bool examine_whole = options_.threshold_mode == GradientThresholdMode::kFixed &&
                             covered > options_.window_full_frame_share * width * height;
  if (examine_whole) {
    // Only the regions that reach a window are measured.
    std::vector<int> all(count);
    std::iota(all.begin(), all.end(), 0);
    const WindowsByRows by_rows(windows, all, reach);
    MeasureWholeImage(grey, options_, s, result,
                      [&](const PixelRect& b) { return by_rows.Reached(b); });
    std::sort(result.detections.begin(), result.detections.end(), SortedByRows);
    // The whole image's detections that a window holds, in their order (by rows).
    std::vector<MarkerDetection>& detections = result.detections;
    result.window_detections.assign(windows.size(), {});
    int kept = 0;
    for (size_t d = 0; d < detections.size(); ++d) {
      bool held = false;
      by_rows.ForEachHolding(detections[d], [&](int w) {
        result.window_detections[w].push_back(kept);
        held = true;
      });
      if (held) detections[kept++] = detections[d];
    }
    detections.resize(kept);
    SortNearestFirst(windows, result);
    return result;
  }
  result.window_detections.assign(windows.size(), {});
  for (int c = 0; c < count; ++c) {
    if (members[c].empty()) continue;
    const PixelRect& bounds = cluster_bounds[c];
    const WindowsByRows by_rows(windows, members[c], reach);
    const auto reaches_a_disc = [&](const PixelRect& b) { return by_rows.Reached(b); };
    // The cluster's rect first; a region it cuts that can reach a disc is followed in rects of
    // its own around it, grown by kGrowStep on the sides where it is cut, until it is whole (at
    // most max_growth beyond the cluster's rect). Every region that can hold a detection in a
    // disc has a pixel in the cluster's rect (see `reach`), where it was whole or is followed:
    // in a rect that follows a region, only that region is looked at (found by a pixel of its
    // edges, which every rect holding it sets).
    const PixelRect first = Clip(bounds, width, height);
    if (first.empty()) continue;
    const PixelRect limit = Clip({bounds.x0 - max_growth, bounds.y0 - max_growth,
                                  bounds.x1 + max_growth, bounds.y1 + max_growth},
                                 width, height);
    struct Examined {
      PixelRect rect;
      int seed_x = -1, seed_y = -1;  // The followed region's pixel; -1: the cluster's rect.
    };
    std::vector<Examined> pending = {{first}};
    while (!pending.empty() && !result.candidates_capped) {
      const Examined examined = pending.back();
      pending.pop_back();
      const PixelRect& rect = examined.rect;
      ClosedEdgeMask(grey, rect, result.gradient_threshold, options_.close_gaps,
                     EdgeSideSign(options_), EdgeSideMargin(options_), s);
      FillAndLabel(grey, rect, width, height, options_.max_area_px, EdgeSideSign(options_), s);
      result.components += static_cast<int>(s.components.size());
      int followed = -1;
      if (examined.seed_x >= 0) {
        const int j = examined.seed_y - rect.y0;
        for (int k = s.filled_row_begin[j]; k < s.filled_row_begin[j + 1]; ++k) {
          if (rect.x0 + s.filled_runs[k].x0 <= examined.seed_x &&
              examined.seed_x < rect.x0 + s.filled_runs[k].x1)
            followed = s.run_component[k];
        }
        if (followed < 0) continue;  // Not met: an edge pixel is set in every rect holding it.
      }
      const int k_begin = followed >= 0 ? followed : 0;
      const int k_end = followed >= 0 ? followed + 1 : static_cast<int>(s.components.size());
      for (int k = k_begin; k < k_end; ++k) {
        const Component& component = s.components[k];
        if (component.area > options_.max_area_px || component.encloses_large_hole) continue;
        const PixelRect& b = component.bbox;
        if (!MeasurableWithin(component, rect, width, height, margin)) {
          if (!component.cut_by_rect && component.area < options_.min_area_px) continue;
          if (!reaches_a_disc(b)) continue;
          // Grown by kGrowStep where it touches a side inside the image, else by the margin
          // that its measurement needs.
          const PixelRect around =
              Clip({b.x0 == rect.x0 ? std::max(rect.x0 - kGrowStep, limit.x0) : b.x0 - margin,
                    b.y0 == rect.y0 ? std::max(rect.y0 - kGrowStep, limit.y0) : b.y0 - margin,
                    b.x1 == rect.x1 ? std::min(rect.x1 + kGrowStep, limit.x1) : b.x1 + margin,
                    b.y1 == rect.y1 ? std::min(rect.y1 + kGrowStep, limit.y1) : b.y1 + margin},
                   width, height);
          // No further to grow on a side where it is cut: longer than the limit, not reported.
          const bool grows = (b.x0 > rect.x0 || around.x0 < rect.x0 || rect.x0 == 0) &&
                             (b.y0 > rect.y0 || around.y0 < rect.y0 || rect.y0 == 0) &&
                             (b.x1 < rect.x1 || around.x1 > rect.x1 || rect.x1 == width) &&
                             (b.y1 < rect.y1 || around.y1 > rect.y1 || rect.y1 == height);
          if (grows) {
            // The seed: the first pixel of an edge run of its first row (a filled run may start
            // with a filled hole, which a larger rect may not fill).
            const int j = s.run_row[component.first_run];
            int seed_x = s.filled_runs[component.first_run].x0;
            for (int f = s.fg_row_begin[j]; f < s.fg_row_begin[j + 1]; ++f) {
              if (s.fg_to_filled[f] == component.first_run) {
                seed_x = s.fg_runs[f].x0;
                break;
              }
            }
            pending.push_back({around, rect.x0 + seed_x, rect.y0 + j});
          }
          continue;
        }
        if (component.area < options_.min_area_px || !reaches_a_disc(b)) continue;
        int measured = s.measured_regions.Find(component.key);
        if (measured < 0) {
          if (result.candidates == options_.max_candidates) {
            NoteCap(options_, result);
            break;
          }
          ++result.candidates;
          std::vector<MarkerDetection>& detections = s.measured_regions.detections();
          const int begin = static_cast<int>(detections.size());
          MeasureComponent(grey, rect, component, options_, s, detections);
          measured = s.measured_regions.Add(component.key, begin);
        }
        // A detection is named by its region's key and its place among the region's detections.
        const std::span<const MarkerDetection> region_detections = s.measured_regions.Of(measured);
        for (size_t d = 0; d < region_detections.size(); ++d) {
          const MarkerDetection& detection = region_detections[d];
          const int64_t key = component.key * detections_per_key + static_cast<int64_t>(d);
          by_rows.ForEachHolding(detection, [&](int w) { found.push_back({key, w, detection}); });
        }
      }
    }
  }

  // Each marker once (a region is named by its first pixel, whichever rect found it), sorted by
  // rows; each window lists its markers nearest first.
  std::vector<int> order(found.size());
  for (size_t i = 0; i < found.size(); ++i) order[i] = static_cast<int>(i);
  std::sort(order.begin(), order.end(), [&](int a, int b) {
    if (found[a].key != found[b].key) return found[a].key < found[b].key;
    return found[a].window < found[b].window;
  });
  std::vector<int> unique;  // One index into `found` per marker.
  for (int i : order)
    if (unique.empty() || found[unique.back()].key != found[i].key) unique.push_back(i);
  std::sort(unique.begin(), unique.end(),
            [&](int a, int b) { return SortedByRows(found[a].detection, found[b].detection); });
  std::vector<std::pair<int64_t, int>> index_of_key;
  for (size_t d = 0; d < unique.size(); ++d) {
    result.detections.push_back(found[unique[d]].detection);
    index_of_key.push_back({found[unique[d]].key, static_cast<int>(d)});
  }
  std::sort(index_of_key.begin(), index_of_key.end());
  // Once per window, though a region whole in two of a cluster's rects was found in both.
  for (size_t i = 0; i < order.size(); ++i) {
    const Found& f = found[order[i]];
    if (i > 0 && found[order[i - 1]].key == f.key && found[order[i - 1]].window == f.window)
      continue;
    const auto it = std::lower_bound(index_of_key.begin(), index_of_key.end(),
                                     std::pair<int64_t, int>{f.key, -1});
    result.window_detections[f.window].push_back(it->second);
  }
  SortNearestFirst(windows, result);
  return result;
}

}  // namespace facecap
