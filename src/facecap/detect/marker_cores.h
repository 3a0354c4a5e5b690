#pragma once

// The cores of the markers inside one labelled region, for regions that hold more than one
// marker or a marker and a lit feature (issue 5 item 1; the interior fill of paper 3.1 joins
// whatever one edge ring encloses). Two markers whose images touch (one partly behind the
// other near the lips), or markers sitting on a lit lip whose own edges join them, make one
// region: elongated, it failed the roundness check, or it passed with its centroid between the
// markers, and every marker in it was lost (standard take: 106 of the 582 visible markers
// missed, 82 of them on the lower lip, many seen face on).
//
// A core is the part of a marker brighter (darker, for dark markers) than three quarters of the
// way from the region's faintest pixel to the marker's peak, split from the next marker at the
// saddle between them: the regions of a component tree of the grey levels (as in MSER, Matas et al.
// 2002), a maximum counting as a marker when it stands at least `min_depth` grey levels above
// where it meets another. Noise on a marker's plateau makes maxima only a few grey levels deep,
// which join their marker's core.

#include <vector>

namespace facecap {

struct CorePixel {
  int x = 0, y = 0;
  int value =
      0;  // Grey level in the marker's direction: grey for bright markers, 255 - grey for dark.
};

struct MarkerCoresScratch {
  std::vector<int> order, parent, peak, next, last, grid;
  std::vector<char> recorded;
};

// The cores in a region (its pixels, 8-connected, in any order): each a list of indices into
// `pixels`, in the order the cores were found. None when no two maxima min_depth deep meet and
// none stands 2 x min_depth above the region's faintest pixel. One core: the region holds one
// marker, or one marker and fainter skin.
std::vector<std::vector<int>> MarkerCores(const std::vector<CorePixel>& pixels, int min_depth,
                                          MarkerCoresScratch& scratch);

}  // namespace facecap
