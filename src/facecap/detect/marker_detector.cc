#include "facecap/detect/marker_detector.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <opencv2/imgproc.hpp>
#include <string>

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

// A run of foreground (or background) pixels [x0, x1) in one row, columns relative to the rect.
struct Run {
  int32_t x0;
  int32_t x1;
};

// A labelled region of the filled mask.
struct Component {
  int area = 0;
  PixelRect bbox;     // Image coordinates.
  int64_t key = 0;    // y * width + x of its first pixel in raster order: names it in any rect.
  int first_run = 0;  // Index of its first filled run.
  bool cut_by_rect = false;  // Touches a side of the examined rect that lies inside the image.
  // Rings around a background region larger than max_area_px: whole, the region is too large.
  bool encloses_large_hole = false;
};

constexpr int kMaxMagnitude = 2040;  // |gx| + |gy| of the 3x3 Sobel on 8-bit grey.

int FindRoot(std::vector<int>& parent, int i) {
  int root = i;
  while (parent[root] != root) root = parent[root];
  while (parent[i] != root) {
    const int next = parent[i];
    parent[i] = root;
    i = next;
  }
  return root;
}

// The smaller index becomes the root, so that labels follow raster order deterministically.
void Unite(std::vector<int>& parent, int a, int b) {
  a = FindRoot(parent, a);
  b = FindRoot(parent, b);
  if (a < b) {
    parent[b] = a;
  } else if (b < a) {
    parent[a] = b;
  }
}

// Appends the runs of non-zero bytes of `row[0, width)` to `runs`. Skips eight bytes at a time
// over the long stretches of background (and of foreground) that make up most of a row.
void ExtractRuns(const uint8_t* row, int width, std::vector<Run>& runs) {
  constexpr uint64_t kAllOnes = 0x0101010101010101ull;
  int x = 0;
  while (x < width) {
    uint64_t word;
    while (x + 8 <= width && (std::memcpy(&word, row + x, 8), word == 0)) x += 8;
    while (x < width && row[x] == 0) ++x;
    if (x >= width) break;
    const int start = x;
    while (x + 8 <= width && (std::memcpy(&word, row + x, 8), word == kAllOnes)) x += 8;
    while (x < width && row[x] != 0) ++x;
    runs.push_back({start, x});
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
  if (!std::isfinite(min_contrast)) throw fail("min_contrast", "must be finite");
  if (min_centre_grey < 0 || min_centre_grey > 255)
    throw fail("min_centre_grey", "must be in [0, 255]");
  if (max_centre_grey < 0 || max_centre_grey > 255)
    throw fail("max_centre_grey", "must be in [0, 255]");
  if (!(min_roundness >= 0 && min_roundness <= 1)) throw fail("min_roundness", "must be in [0, 1]");
  if (max_candidates < 1) throw fail("max_candidates", "must be >= 1");
}

struct MarkerDetector::Scratch {
  cv::Mat grey;  // The grey conversion of a colour input.

  // Rows of the three masks, each over its own rect: edges over rect + 2, dilated over rect + 1,
  // closed over rect (the closing of a pixel depends on the edges within 2 pixels of it).
  std::vector<uint8_t> edge, dilated, closed;
  std::vector<int16_t> smooth, diff;  // One row of the separable Sobel.
  std::vector<uint16_t> magnitude;    // One row of |gx| + |gy|.
  std::vector<uint8_t> or_row;
  std::vector<uint32_t> histogram;

  std::vector<Run> fg_runs, bg_runs, filled_runs;
  std::vector<int> fg_row_begin, bg_row_begin, filled_row_begin;
  std::vector<int> bg_parent, bg_area, fg_parent, run_component;
  std::vector<uint8_t> bg_touches, bg_touches_any, bg_hole;
  std::vector<int> fg_to_filled, bg_sole_component;
  std::vector<int> root_component;
  std::vector<Component> components;

  std::vector<uint8_t> mask_self, mask_other, mask_grown, mask_outer, mask_near_other, mask_tmp;
};

namespace {

// Writes the edge decisions (|gx| + |gy| >= threshold) of image row y, columns [xa, xb), to
// out[0, xb - xa). Requires 1 <= y <= height - 2 and 1 <= xa <= xb <= width - 1. One fused pass:
// the separable Sobel (vertical smoothing and difference, then horizontal), magnitude and
// threshold in 16-bit integers, in loops the compiler vectorises.
void SobelMagnitudeRow(const cv::Mat& grey, int y, int xa, int xb, MarkerDetector::Scratch& s) {
  const int n = xb - xa;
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
  for (int i = 0; i < n; ++i) {
    const int16_t gx = static_cast<int16_t>(smooth[i + 2] - smooth[i]);
    const int16_t gy = static_cast<int16_t>(diff[i] + 2 * diff[i + 1] + diff[i + 2]);
    const int16_t ax = gx < 0 ? static_cast<int16_t>(-gx) : gx;
    const int16_t ay = gy < 0 ? static_cast<int16_t>(-gy) : gy;
    magnitude[i] = static_cast<uint16_t>(ax + ay);
  }
}

void ThresholdRow(const uint16_t* magnitude, int n, int threshold, uint8_t* out) {
  const uint16_t t = static_cast<uint16_t>(threshold);
  for (int i = 0; i < n; ++i) out[i] = magnitude[i] >= t ? 1 : 0;
}

void EnsureRowBuffers(MarkerDetector::Scratch& s, int width) {
  if (static_cast<int>(s.smooth.size()) < width + 8) {
    s.smooth.resize(width + 8);
    s.diff.resize(width + 8);
    s.magnitude.resize(width + 8);
    s.or_row.resize(width + 8);
  }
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

// The closed edge mask over `rect`, in s.closed (rect.width() bytes a row). Exactly the
// full-image result restricted to `rect`: edges are computed over rect + 2 from the real image
// around it, the image's outermost pixels have no gradient (no edge), and pixels outside the
// image take no part in the closing (ignored by the dilation and by the erosion).
void ClosedEdgeMask(const cv::Mat& grey, const PixelRect& rect, int threshold, bool close_gaps,
                    MarkerDetector::Scratch& s) {
  const int width = grey.cols, height = grey.rows;
  const int w = rect.width(), h = rect.height();
  const int margin = close_gaps ? 2 : 0;
  const int ew = w + 2 * margin, eh = h + 2 * margin;
  const int ex0 = rect.x0 - margin, ey0 = rect.y0 - margin;
  EnsureRowBuffers(s, ew);
  uint8_t* edge;
  if (close_gaps) {
    s.edge.assign(static_cast<size_t>(ew) * eh, 0);
    edge = s.edge.data();
  } else {
    s.closed.assign(static_cast<size_t>(w) * h, 0);
    edge = s.closed.data();
  }
  // Edges where the Sobel is defined: 1 <= x <= width - 2, 1 <= y <= height - 2.
  const int xa = std::max(ex0, 1), xb = std::min(ex0 + ew, width - 1);
  if (xb > xa) {
    for (int y = std::max(ey0, 1); y < std::min(ey0 + eh, height - 1); ++y) {
      SobelMagnitudeRow(grey, y, xa, xb, s);
      ThresholdRow(s.magnitude.data(), xb - xa, threshold,
                   edge + static_cast<size_t>(y - ey0) * ew + (xa - ex0));
    }
  }
  if (!close_gaps) return;

  // Dilation over rect + 1: out-of-image edges are 0 already; out-of-image results are set to 1,
  // the neutral value of the erosion that follows.
  const int dw = w + 2, dh = h + 2, dx0 = rect.x0 - 1, dy0 = rect.y0 - 1;
  s.dilated.resize(static_cast<size_t>(dw) * dh);
  uint8_t* or_row = s.or_row.data();
  for (int j = 0; j < dh; ++j) {
    uint8_t* out = s.dilated.data() + static_cast<size_t>(j) * dw;
    const int y = dy0 + j;
    if (y < 0 || y >= height) {
      std::memset(out, 1, dw);
      continue;
    }
    const uint8_t* e0 = edge + static_cast<size_t>(j) * ew;
    const uint8_t* e1 = e0 + ew;
    const uint8_t* e2 = e1 + ew;
    for (int i = 0; i < ew; ++i) or_row[i] = e0[i] | e1[i] | e2[i];
    for (int i = 0; i < dw; ++i) out[i] = or_row[i] | or_row[i + 1] | or_row[i + 2];
    if (dx0 < 0) out[0] = 1;
    if (dx0 + dw > width) out[dw - 1] = 1;
  }
  // Erosion over rect.
  s.closed.resize(static_cast<size_t>(w) * h);
  for (int j = 0; j < h; ++j) {
    const uint8_t* d0 = s.dilated.data() + static_cast<size_t>(j) * dw;
    const uint8_t* d1 = d0 + dw;
    const uint8_t* d2 = d1 + dw;
    uint8_t* out = s.closed.data() + static_cast<size_t>(j) * w;
    for (int i = 0; i < dw; ++i) or_row[i] = d0[i] & d1[i] & d2[i];
    for (int i = 0; i < w; ++i) out[i] = or_row[i] & or_row[i + 1] & or_row[i + 2];
  }
}

// Interior fill and labelling over `rect`, from s.closed: background regions (4-connected) that
// touch no side of the rect lying inside the image and hold at most max_area_px pixels are the
// interiors of closed rings and join the foreground; the foreground is then labelled
// (8-connected). Run-length throughout: the work grows with the number of runs, not of pixels.
void FillAndLabel(const PixelRect& rect, int image_width, int image_height, int max_area_px,
                  MarkerDetector::Scratch& s) {
  const int w = rect.width(), h = rect.height();
  const bool left_inside = rect.x0 > 0, right_inside = rect.x1 < image_width;
  const bool top_inside = rect.y0 > 0, bottom_inside = rect.y1 < image_height;

  s.fg_runs.clear();
  s.fg_row_begin.resize(h + 1);
  for (int j = 0; j < h; ++j) {
    s.fg_row_begin[j] = static_cast<int>(s.fg_runs.size());
    ExtractRuns(s.closed.data() + static_cast<size_t>(j) * w, w, s.fg_runs);
  }
  s.fg_row_begin[h] = static_cast<int>(s.fg_runs.size());

  // Background runs: the gaps before, between and after the foreground runs of each row (n + 1
  // per row, some empty).
  s.bg_runs.clear();
  s.bg_row_begin.resize(h + 1);
  for (int j = 0; j < h; ++j) {
    s.bg_row_begin[j] = static_cast<int>(s.bg_runs.size());
    int x = 0;
    for (int k = s.fg_row_begin[j]; k < s.fg_row_begin[j + 1]; ++k) {
      s.bg_runs.push_back({x, s.fg_runs[k].x0});
      x = s.fg_runs[k].x1;
    }
    s.bg_runs.push_back({x, w});
  }
  s.bg_row_begin[h] = static_cast<int>(s.bg_runs.size());
  const int bg_count = static_cast<int>(s.bg_runs.size());
  s.bg_parent.resize(bg_count);
  for (int i = 0; i < bg_count; ++i) s.bg_parent[i] = i;
  for (int j = 1; j < h; ++j) {
    int a = s.bg_row_begin[j - 1], b = s.bg_row_begin[j];
    const int a_end = s.bg_row_begin[j], b_end = s.bg_row_begin[j + 1];
    while (a < a_end && b < b_end) {
      const Run& ra = s.bg_runs[a];
      const Run& rb = s.bg_runs[b];
      if (ra.x1 <= ra.x0 || ra.x1 <= rb.x0) {
        ++a;
      } else if (rb.x1 <= rb.x0 || rb.x1 <= ra.x0) {
        ++b;
      } else {
        Unite(s.bg_parent, a, b);
        if (ra.x1 < rb.x1) {
          ++a;
        } else {
          ++b;
        }
      }
    }
  }
  s.bg_area.assign(bg_count, 0);
  s.bg_touches.assign(bg_count, 0);
  s.bg_touches_any.assign(bg_count, 0);
  for (int j = 0; j < h; ++j) {
    const bool row_touches = (j == 0 && top_inside) || (j == h - 1 && bottom_inside);
    for (int k = s.bg_row_begin[j]; k < s.bg_row_begin[j + 1]; ++k) {
      const Run& run = s.bg_runs[k];
      if (run.x1 <= run.x0) continue;
      const int root = FindRoot(s.bg_parent, k);
      s.bg_area[root] += run.x1 - run.x0;
      if (row_touches || (run.x0 == 0 && left_inside) || (run.x1 == w && right_inside))
        s.bg_touches[root] = 1;
      if (j == 0 || j == h - 1 || run.x0 == 0 || run.x1 == w) s.bg_touches_any[root] = 1;
    }
  }
  s.bg_hole.resize(bg_count);
  for (int k = 0; k < bg_count; ++k) {
    const int root = FindRoot(s.bg_parent, k);
    s.bg_hole[k] = s.bg_touches[root] == 0 && s.bg_area[root] <= max_area_px &&
                   s.bg_runs[k].x1 > s.bg_runs[k].x0;
  }

  // Filled runs: foreground runs joined across the holes between them.
  s.filled_runs.clear();
  s.filled_row_begin.resize(h + 1);
  s.fg_to_filled.resize(s.fg_runs.size());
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
  for (int j = 1; j < h; ++j) {
    int a = s.filled_row_begin[j - 1], b = s.filled_row_begin[j];
    const int a_end = s.filled_row_begin[j], b_end = s.filled_row_begin[j + 1];
    while (a < a_end && b < b_end) {
      const Run& ra = s.filled_runs[a];
      const Run& rb = s.filled_runs[b];
      if (ra.x1 < rb.x0) {  // 8-connected: touching diagonally counts.
        ++a;
      } else if (rb.x1 < ra.x0) {
        ++b;
      } else {
        Unite(s.fg_parent, a, b);
        if (ra.x1 < rb.x1) {
          ++a;
        } else {
          ++b;
        }
      }
    }
  }

  s.components.clear();
  s.root_component.assign(run_count, -1);
  s.run_component.resize(run_count);
  for (int j = 0; j < h; ++j) {
    const int y = rect.y0 + j;
    for (int k = s.filled_row_begin[j]; k < s.filled_row_begin[j + 1]; ++k) {
      const Run& run = s.filled_runs[k];
      const int root = FindRoot(s.fg_parent, k);
      int c = s.root_component[root];
      if (c < 0) {
        c = static_cast<int>(s.components.size());
        s.root_component[root] = c;
        Component component;
        component.bbox = {rect.x0 + run.x0, y, rect.x0 + run.x1, y + 1};
        component.key = static_cast<int64_t>(y) * image_width + rect.x0 + run.x0;
        component.first_run = k;
        s.components.push_back(component);
      }
      s.run_component[k] = c;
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
  s.bg_sole_component.assign(bg_count, kNone);
  for (int j = 0; j < h; ++j) {
    const int fg_begin = s.fg_row_begin[j], n = s.fg_row_begin[j + 1] - fg_begin;
    for (int k = 1; k < n; ++k) {  // Gaps between two foreground runs only.
      const int b = s.bg_row_begin[j] + k;
      if (s.bg_hole[b] || s.bg_runs[b].x1 <= s.bg_runs[b].x0) continue;
      const int root = FindRoot(s.bg_parent, b);
      if (s.bg_touches_any[root] || s.bg_area[root] <= max_area_px) continue;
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

double Bilinear(const cv::Mat& grey, double x, double y) {
  const double cx = std::clamp(x, 0.0, grey.cols - 1.0), cy = std::clamp(y, 0.0, grey.rows - 1.0);
  const int x0 = std::min(static_cast<int>(cx), grey.cols - 2 < 0 ? 0 : grey.cols - 2);
  const int y0 = std::min(static_cast<int>(cy), grey.rows - 2 < 0 ? 0 : grey.rows - 2);
  const int x1 = std::min(x0 + 1, grey.cols - 1), y1 = std::min(y0 + 1, grey.rows - 1);
  const double fx = cx - x0, fy = cy - y0;
  const double top = (1 - fx) * grey.at<uint8_t>(y0, x0) + fx * grey.at<uint8_t>(y0, x1);
  const double bottom = (1 - fx) * grey.at<uint8_t>(y1, x0) + fx * grey.at<uint8_t>(y1, x1);
  return (1 - fy) * top + fy * bottom;
}

// Sub-pixel measurement of one candidate region (see MarkerDetectorOptions); false when it fails
// a check. Reads s.closed over `rect` (which holds the region and its margin) and the filled runs.
bool MeasureComponent(const cv::Mat& grey, const PixelRect& rect, const Component& component,
                      int component_index, const MarkerDetectorOptions& options,
                      MarkerDetector::Scratch& s, MarkerDetection& detection) {
  const int grow = options.centroid_grow_px, ring = options.background_ring_px;
  const int margin = MeasureMargin(options);
  const PixelRect patch = {
      std::max(component.bbox.x0 - margin, rect.x0), std::max(component.bbox.y0 - margin, rect.y0),
      std::min(component.bbox.x1 + margin, rect.x1), std::min(component.bbox.y1 + margin, rect.y1)};
  const int pw = patch.width(), ph = patch.height();
  // Masks over the patch, each with a one-pixel frame of zeros (stride ps): the region, the
  // closed edges of anything else, the region grown by `grow` and by `grow + ring` (dilations
  // by the 3x3 square: chessboard distance), and the 3x3 neighbourhood of the other edges.
  const int ps = pw + 2;
  const size_t size = static_cast<size_t>(ps) * (ph + 2);
  for (std::vector<uint8_t>* mask :
       {&s.mask_self, &s.mask_other, &s.mask_grown, &s.mask_outer, &s.mask_near_other, &s.mask_tmp})
    mask->assign(size, 0);
  uint8_t* self = s.mask_self.data();
  uint8_t* other = s.mask_other.data();
  const int rw = rect.width();
  for (int j = 0; j < ph; ++j) {
    std::memcpy(
        other + static_cast<size_t>(j + 1) * ps + 1,
        s.closed.data() + static_cast<size_t>(patch.y0 + j - rect.y0) * rw + (patch.x0 - rect.x0),
        pw);
  }
  for (int y = component.bbox.y0; y < component.bbox.y1; ++y) {
    const int row = y - rect.y0;
    for (int k = s.filled_row_begin[row]; k < s.filled_row_begin[row + 1]; ++k) {
      if (s.run_component[k] != component_index) continue;
      const Run& run = s.filled_runs[k];
      const size_t at =
          static_cast<size_t>(y - patch.y0 + 1) * ps + (rect.x0 + run.x0 - patch.x0 + 1);
      std::memset(self + at, 1, run.x1 - run.x0);
      std::memset(other + at, 0, run.x1 - run.x0);
    }
  }
  auto dilate = [&](const uint8_t* source, uint8_t* target) {
    uint8_t* column_or = s.or_row.data();
    for (int j = 1; j <= ph; ++j) {
      const uint8_t* r0 = source + static_cast<size_t>(j - 1) * ps;
      const uint8_t* r1 = r0 + ps;
      const uint8_t* r2 = r1 + ps;
      for (int i = 0; i < ps; ++i) column_or[i] = r0[i] | r1[i] | r2[i];
      uint8_t* out = target + static_cast<size_t>(j) * ps;
      for (int i = 1; i <= pw; ++i) out[i] = column_or[i - 1] | column_or[i] | column_or[i + 1];
    }
  };
  EnsureRowBuffers(s, ps);
  uint8_t* grown = s.mask_grown.data();
  uint8_t* outer = s.mask_outer.data();
  uint8_t* near_other = s.mask_near_other.data();
  std::memcpy(grown, self, size);
  for (int k = 0; k < grow; ++k) {
    dilate(grown, s.mask_tmp.data());
    std::swap(s.mask_grown, s.mask_tmp);
    grown = s.mask_grown.data();
  }
  std::memcpy(outer, grown, size);
  for (int k = 0; k < ring; ++k) {
    dilate(outer, s.mask_tmp.data());
    std::swap(s.mask_outer, s.mask_tmp);
    outer = s.mask_outer.data();
  }
  dilate(other, near_other);

  // Coordinates relative to the region's box centre keep the sums well conditioned.
  const double ox = 0.5 * (component.bbox.x0 + component.bbox.x1 - 1);
  const double oy = 0.5 * (component.bbox.y0 + component.bbox.y1 - 1);

  // Background plane a + b u + c v, least squares over the ring: the pixels of the outer growth
  // beyond the grown region, away from other edges.
  double n = 0, su = 0, sv = 0, suu = 0, suv = 0, svv = 0, si = 0, sui = 0, svi = 0;
  for (int j = 0; j < ph; ++j) {
    const uint8_t* pixels = grey.ptr<uint8_t>(patch.y0 + j) + patch.x0;
    const size_t row = static_cast<size_t>(j + 1) * ps + 1;
    const double v = patch.y0 + j - oy;
    for (int i = 0; i < pw; ++i) {
      if (!outer[row + i] || grown[row + i] || near_other[row + i]) continue;
      const double u = patch.x0 + i - ox, value = pixels[i];
      n += 1;
      su += u;
      sv += v;
      suu += u * u;
      suv += u * v;
      svv += v * v;
      si += value;
      sui += u * value;
      svi += v * value;
    }
  }
  if (n < 1) return false;
  double plane_a = si / n, plane_b = 0, plane_c = 0;
  // Normal equations [n su sv; su suu suv; sv suv svv] [a b c]^T = [si sui svi]^T by Cramer's
  // rule; a ring too small or too one-sided for a plane keeps the constant mean.
  const double det =
      n * (suu * svv - suv * suv) - su * (su * svv - suv * sv) + sv * (su * suv - suu * sv);
  if (n >= 6 && std::abs(det) > 1e-6 * n * n * n) {
    plane_a = (si * (suu * svv - suv * suv) - su * (sui * svv - suv * svi) +
               sv * (sui * suv - suu * svi)) /
              det;
    plane_b =
        (n * (sui * svv - suv * svi) - si * (su * svv - suv * sv) + sv * (su * svi - sui * sv)) /
        det;
    plane_c =
        (n * (suu * svi - sui * suv) - su * (su * svi - sui * sv) + si * (su * suv - suu * sv)) /
        det;
  }

  // Intensity-weighted centroid over the grown region, background removed; the second moments
  // (for the roundness) from the non-negative weights only, so that they stay a covariance.
  const double sign = options.polarity == MarkerPolarity::kBright ? 1.0 : -1.0;
  double w_sum = 0, wu = 0, wv = 0;
  double m_sum = 0, mu = 0, mv = 0, muu = 0, muv = 0, mvv = 0;
  for (int j = 0; j < ph; ++j) {
    const uint8_t* pixels = grey.ptr<uint8_t>(patch.y0 + j) + patch.x0;
    const size_t row = static_cast<size_t>(j + 1) * ps + 1;
    const double v = patch.y0 + j - oy;
    for (int i = 0; i < pw; ++i) {
      if (!grown[row + i] || other[row + i]) continue;
      const double u = patch.x0 + i - ox;
      const double weight = sign * (pixels[i] - (plane_a + plane_b * u + plane_c * v));
      w_sum += weight;
      wu += weight * u;
      wv += weight * v;
      if (weight > 0) {
        m_sum += weight;
        mu += weight * u;
        mv += weight * v;
        muu += weight * u * u;
        muv += weight * u * v;
        mvv += weight * v * v;
      }
    }
  }
  if (!(w_sum > 0) || !(m_sum > 0)) return false;
  const double cu = wu / w_sum, cv = wv / w_sum;
  detection.x_px = ox + cu;
  detection.y_px = oy + cv;
  if (detection.x_px < patch.x0 || detection.x_px > patch.x1 - 1 || detection.y_px < patch.y0 ||
      detection.y_px > patch.y1 - 1)
    return false;

  const double centre_grey = Bilinear(grey, detection.x_px, detection.y_px);
  detection.contrast = sign * (centre_grey - (plane_a + plane_b * cu + plane_c * cv));
  if (detection.contrast < options.min_contrast) return false;
  if (options.polarity == MarkerPolarity::kBright && centre_grey < options.min_centre_grey)
    return false;
  if (options.polarity == MarkerPolarity::kDark && centre_grey > options.max_centre_grey)
    return false;

  const double mean_u = mu / m_sum, mean_v = mv / m_sum;
  const double cuu = muu / m_sum - mean_u * mean_u, cvv = mvv / m_sum - mean_v * mean_v;
  const double cuv = muv / m_sum - mean_u * mean_v;
  const double half_trace = 0.5 * (cuu + cvv);
  const double root = std::sqrt(std::max(0.0, 0.25 * (cuu - cvv) * (cuu - cvv) + cuv * cuv));
  const double lambda_max = half_trace + root, lambda_min = half_trace - root;
  detection.roundness = lambda_max > 0 ? std::sqrt(std::max(0.0, lambda_min) / lambda_max) : 0;
  if (detection.roundness < options.min_roundness) return false;

  detection.area_px = component.area;
  const PixelRect& b = component.bbox;
  detection.touches_image_border =
      b.x0 <= 1 || b.y0 <= 1 || b.x1 >= grey.cols - 1 || b.y1 >= grey.rows - 1;
  return true;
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

bool SortedByRows(const MarkerDetection& a, const MarkerDetection& b) {
  if (a.y_px != b.y_px) return a.y_px < b.y_px;
  return a.x_px < b.x_px;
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
  Scratch& s = *scratch_;
  MarkerDetectionResult result;
  const cv::Mat& grey = GreyOf(image, s, result);
  const PixelRect whole = {0, 0, grey.cols, grey.rows};
  result.gradient_threshold = options_.threshold_mode == GradientThresholdMode::kFixed
                                  ? options_.gradient_threshold
                                  : AutomaticThreshold(grey, {whole}, options_, s);
  ClosedEdgeMask(grey, whole, result.gradient_threshold, options_.close_gaps, s);
  FillAndLabel(whole, grey.cols, grey.rows, options_.max_area_px, s);
  result.components = static_cast<int>(s.components.size());
  for (int c = 0; c < result.components; ++c) {
    const Component& component = s.components[c];
    if (component.area < options_.min_area_px || component.area > options_.max_area_px ||
        component.encloses_large_hole)
      continue;
    if (result.candidates == options_.max_candidates) {
      NoteCap(options_, result);
      break;
    }
    ++result.candidates;
    MarkerDetection detection;
    if (MeasureComponent(grey, whole, component, c, options_, s, detection))
      result.detections.push_back(detection);
  }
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
  // A region cut by a window's rect is re-examined in a rect grown by kGrowStep on the cut sides,
  // up to max_growth beyond the first rect; a region longer than that is not reported.
  constexpr int kGrowStep = 8;
  const int max_growth =
      2 * static_cast<int>(std::ceil(std::sqrt(static_cast<double>(options_.max_area_px))));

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
    first_rects[w] = {x0, y0, x1, y1};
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
  for (size_t w = 0; w < windows.size(); ++w) {
    const SearchWindow& window = windows[w];
    const double r2 = window.radius_px * window.radius_px;
    const PixelRect first = first_rects[w];
    // First the window's own square: a region with its centroid inside the disc reaches into it,
    // and is whole in the square or cut by it (then the rect grows).
    const PixelRect square = first;
    PixelRect wanted = first;
    PixelRect rect = Clip(wanted, width, height);
    if (rect.empty()) {
      result.window_detections.emplace_back();
      continue;
    }
    while (true) {
      ClosedEdgeMask(grey, rect, result.gradient_threshold, options_.close_gaps, s);
      FillAndLabel(rect, width, height, options_.max_area_px, s);
      PixelRect grown = wanted;
      for (const Component& component : s.components) {
        // Larger still when whole.
        if (component.area > options_.max_area_px || component.encloses_large_hole) continue;
        if (MeasurableWithin(component, rect, width, height, margin)) continue;
        const PixelRect& b = component.bbox;
        if (b.x1 <= square.x0 || b.x0 >= square.x1 || b.y1 <= square.y0 || b.y0 >= square.y1)
          continue;
        if (b.x0 - margin < rect.x0 && rect.x0 > 0)
          grown.x0 = std::max(wanted.x0 - kGrowStep, first.x0 - max_growth);
        if (b.y0 - margin < rect.y0 && rect.y0 > 0)
          grown.y0 = std::max(wanted.y0 - kGrowStep, first.y0 - max_growth);
        if (b.x1 + margin > rect.x1 && rect.x1 < width)
          grown.x1 = std::min(wanted.x1 + kGrowStep, first.x1 + max_growth);
        if (b.y1 + margin > rect.y1 && rect.y1 < height)
          grown.y1 = std::min(wanted.y1 + kGrowStep, first.y1 + max_growth);
      }
      const PixelRect grown_rect = Clip(grown, width, height);
      if (grown_rect.x0 == rect.x0 && grown_rect.y0 == rect.y0 && grown_rect.x1 == rect.x1 &&
          grown_rect.y1 == rect.y1)
        break;
      wanted = grown;
      rect = grown_rect;
    }
    result.components += static_cast<int>(s.components.size());
    for (int c = 0; c < static_cast<int>(s.components.size()); ++c) {
      const Component& component = s.components[c];
      if (component.area < options_.min_area_px || component.area > options_.max_area_px ||
          component.encloses_large_hole)
        continue;
      if (!MeasurableWithin(component, rect, width, height, margin)) continue;
      const PixelRect& b = component.bbox;
      if (b.x1 <= square.x0 || b.x0 >= square.x1 || b.y1 <= square.y0 || b.y0 >= square.y1)
        continue;  // The centroid lies inside the box, so outside the window's disc.
      if (result.candidates == options_.max_candidates) {
        if (!result.candidates_capped) NoteCap(options_, result);
        break;
      }
      ++result.candidates;
      MarkerDetection detection;
      if (!MeasureComponent(grey, rect, component, c, options_, s, detection)) continue;
      const double dx = detection.x_px - window.x_px, dy = detection.y_px - window.y_px;
      if (dx * dx + dy * dy > r2) continue;
      found.push_back({component.key, static_cast<int>(w), detection});
    }
    result.window_detections.emplace_back();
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
  for (const Found& f : found) {
    const auto it = std::lower_bound(index_of_key.begin(), index_of_key.end(),
                                     std::pair<int64_t, int>{f.key, -1});
    result.window_detections[f.window].push_back(it->second);
  }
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
  return result;
}

}  // namespace facecap
