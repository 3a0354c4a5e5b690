#include "facecap/detect/marker_cores.h"

#include <algorithm>
#include <array>
#include <climits>

namespace facecap {
namespace {

int Root(std::vector<int>& parent, int i) {
  while (parent[i] != i) {
    parent[i] = parent[parent[i]];
    i = parent[i];
  }
  return i;
}

}  // namespace

std::vector<std::vector<int>> MarkerCores(const std::vector<CorePixel>& pixels, int min_depth,
                                          MarkerCoresScratch& s) {
  std::vector<std::vector<int>> cores;
  const int n = static_cast<int>(pixels.size());
  if (n == 0) return cores;
  int x0 = INT_MAX, y0 = INT_MAX, x1 = INT_MIN, y1 = INT_MIN, faintest = INT_MAX;
  for (const CorePixel& p : pixels) {
    x0 = std::min(x0, p.x);
    y0 = std::min(y0, p.y);
    x1 = std::max(x1, p.x);
    y1 = std::max(y1, p.y);
    faintest = std::min(faintest, p.value);
  }
  // A grid one pixel wider all round, so that every pixel has its 8 neighbours without a bounds
  // check; -1 outside the region, else the pixel's index once it has been reached.
  const int gw = x1 - x0 + 3, gh = y1 - y0 + 3;
  s.grid.assign(static_cast<size_t>(gw) * gh, -1);
  const auto cell = [&](const CorePixel& p) { return (p.y - y0 + 1) * gw + (p.x - x0 + 1); };

  // Brightest first; equal values in raster order, so that the cores depend on the pixels and
  // not on the order they are given in. The labelling gives a region's pixels in raster order,
  // grey levels of 0-255: a counting sort by value (stable) is then that order, at a fraction of
  // the comparison sort's cost; other input is sorted by comparison.
  s.order.resize(n);
  bool raster_grey = true;
  for (int i = 0; i < n && raster_grey; ++i) {
    const CorePixel& p = pixels[i];
    raster_grey =
        p.value >= 0 && p.value <= 255 &&
        (i == 0 || p.y > pixels[i - 1].y || (p.y == pixels[i - 1].y && p.x > pixels[i - 1].x));
  }
  if (raster_grey) {
    // By 256 - value, so that the brightest come first: each value's slots, filled from the end.
    std::array<int, 257> start{};
    for (const CorePixel& p : pixels) ++start[256 - p.value];
    for (int k = 1; k < 257; ++k) start[k] += start[k - 1];
    for (int i = n - 1; i >= 0; --i) s.order[--start[256 - pixels[i].value]] = i;
  } else {
    for (int i = 0; i < n; ++i) s.order[i] = i;
    std::sort(s.order.begin(), s.order.end(), [&](int a, int b) {
      const CorePixel &p = pixels[a], &q = pixels[b];
      if (p.value != q.value) return p.value > q.value;
      return p.y != q.y ? p.y < q.y : p.x < q.x;
    });
  }
  s.parent.resize(n);
  s.peak.resize(n);
  s.next.resize(n);
  s.last.resize(n);
  s.recorded.assign(n, 0);

  const auto record = [&](int root) {
    std::vector<int> core;
    for (int i = root; i >= 0; i = s.next[i]) core.push_back(i);
    cores.push_back(std::move(core));
    s.recorded[root] = 1;
  };
  // A marker's core ends three quarters of the way from the region's faintest pixel to its
  // peak: halfway took in the lit lip beside a marker seen at 65-70 deg from face on, whose peak
  // stands only 30 grey levels above the lip (standard take: those markers' RMS error 0.81 px at
  // halfway, 0.47 px at three quarters).
  const auto past_its_cut = [&](int root, int value) {
    return 4 * value < 3 * s.peak[root] + faintest && s.peak[root] - faintest >= 2 * min_depth;
  };
  constexpr int kOffsets[8][2] = {{-1, -1}, {0, -1}, {1, -1}, {-1, 0},
                                  {1, 0},   {-1, 1}, {0, 1},  {1, 1}};
  int roots[8];
  for (const int i : s.order) {
    const int value = pixels[i].value;
    const int at = cell(pixels[i]);
    int count = 0;
    for (const auto& offset : kOffsets) {
      const int neighbour = s.grid[at + offset[1] * gw + offset[0]];
      if (neighbour < 0) continue;
      const int root = Root(s.parent, neighbour);
      if (std::find(roots, roots + count, root) == roots + count) roots[count++] = root;
    }
    // Each set the pixel joins: a core recorded where its marker's cut is passed, or where it
    // meets another marker (both stand min_depth above the pixel joining them).
    for (int k = 0; k < count; ++k)
      if (!s.recorded[roots[k]] && past_its_cut(roots[k], value)) record(roots[k]);
    int markers = 0;
    for (int k = 0; k < count; ++k)
      if (s.recorded[roots[k]] || s.peak[roots[k]] - value >= min_depth) ++markers;
    if (markers >= 2)
      for (int k = 0; k < count; ++k)
        if (!s.recorded[roots[k]] && s.peak[roots[k]] - value >= min_depth) record(roots[k]);
    // The union: the pixel's own set, then every set it touches, linked into one list.
    s.parent[i] = i;
    s.peak[i] = value;
    s.next[i] = -1;
    s.last[i] = i;
    int root = i;
    for (int k = 0; k < count; ++k) {
      const int other = roots[k];
      const int keep = s.peak[other] >= s.peak[root] ? other : root;
      const int drop = keep == other ? root : other;
      s.parent[drop] = keep;
      s.next[s.last[keep]] = drop;
      s.last[keep] = s.last[drop];
      s.recorded[keep] = s.recorded[keep] || s.recorded[drop];
      root = keep;
    }
    s.grid[at] = i;
  }
  return cores;
}

}  // namespace facecap
