#pragma once

// Marker extraction (paper sections 3.1-3.2, NOTES.md): 3x3 Sobel -> bi-level threshold of the
// gradient magnitude, kept on the marker's side of each edge -> gap filling (3x3 closing,
// optional) -> interior fill -> connected components -> area bounds -> sub-pixel centroid ->
// grey-level check at the centroid -> centre refined on the marker's rim -> sorted order.
// And the search-window mode of the tracking stage (paper section 7): the same measurement
// inside small windows around predicted positions, at a cost that follows the area the windows
// cover.
//
// The pipeline is written by hand rather than composed from OpenCV calls (opencv_baseline.h holds
// that composition, the baseline of bench/detect_bench.cc) because the fused row passes, the
// run-length labelling and the per-window work are several times faster, and the window mode cannot
// be composed from whole-image calls at all. OpenCV is used for cv::Mat and the colour conversion
// only.

#include <cstdint>
#include <memory>
#include <opencv2/core/mat.hpp>
#include <string>
#include <vector>

namespace facecap {

enum class MarkerPolarity {
  kBright,  // Markers brighter than the skin around them (the paper's retro-reflective dots).
  kDark,    // Markers darker than the skin around them (ink dots).
};

enum class GradientThresholdMode {
  // `gradient_threshold` as given. The default: every pixel's edge decision depends on its 3x3
  // neighbourhood alone, so window mode reproduces the full-frame result exactly.
  kFixed,
  // From the magnitude histogram of the pixels examined: automatic_factor x the median
  // magnitude (the median is the noise and shading level on a face image, where edges are a
  // small minority of the pixels), clamped to [automatic_min_threshold, automatic_max_threshold].
  kAutomatic,
};

struct MarkerDetectorOptions {
  MarkerPolarity polarity = MarkerPolarity::kBright;

  // Bi-level threshold on the gradient magnitude |gx| + |gy| of the 3x3 Sobel (0..2040). The L1
  // magnitude, not sqrt(gx^2 + gy^2): it is exact in 16-bit integers (vectorises, no square
  // root), it is what the OpenCV composition convertScaleAbs + add computes, and it differs from
  // the true magnitude by at most a factor sqrt(2) that only moves where a ring's outer edge
  // falls by a fraction of a pixel; the centroid does not depend on it (it is intensity-weighted
  // over the grown region). A sharp step of contrast C gives 4C, a blurred one 2C-3C: 64 keeps
  // markers of contrast >= ~25 grey levels and stays above the noise of sigma <= 3.
  GradientThresholdMode threshold_mode = GradientThresholdMode::kFixed;
  int gradient_threshold = 64;
  double automatic_factor = 6.0;
  int automatic_min_threshold = 24;
  int automatic_max_threshold = 1020;

  // Only the edge pixels on the marker's side of an edge (brighter than the binomial mean of
  // their 3x3 neighbourhood for bright markers, darker for dark ones). The edge between a marker
  // and a darker feature beside it (an eye, the lips, the face's outline) then splits at its
  // middle, where the Laplacian changes sign, so the marker's region stays its own instead of
  // merging with the feature's edges; the marker's region is the inner half of its ring and the
  // filled interior. Still a 3x3 decision per pixel, so window mode stays exact. Where noise
  // breaks the inner half, the interior that the whole ring (edges of either side) encloses is
  // filled as well if it looks like a marker's inside (FillEnclosedByEitherSide in
  // marker_detector.cc); without that, such a ring came out as arcs, two detections 2 px off.
  bool marker_side_edges = true;
  // ... by more than this many grey levels: on a linear ramp between a marker and a feature the
  // Laplacian is noise around 0, and the split must not depend on it.
  double marker_side_margin = 2.0;

  // Gap filling (NOTES.md 3.1-3.2): a 3x3 morphological closing of the edge image joins ring
  // boundaries broken by one or two pixels before the interior fill.
  // Off by default: with marker-side edges a marker's region is whole without it, and on a face
  // the closing bridges the one- or two-pixel gaps between a marker and the lips or an eyelid.
  bool close_gaps = false;

  // Area bounds on the labelled region (edge ring plus filled interior, in pixels; the region is
  // about one pixel wider all round than the marker's disc). Background regions enclosed by
  // edges are filled only up to max_area_px, so that the face's own outline is never filled.
  int min_area_px = 5;
  int max_area_px = 1500;

  // Sub-pixel centroid: intensity-weighted over the region grown by centroid_grow_px, after
  // subtracting the local background: a plane a + b x + c y fitted to the ring of width
  // background_ring_px around the grown region (pixels of other regions excluded), so that a
  // shading gradient under the marker does not pull the centroid. The region is already about a
  // pixel wider than the disc, so a growth of one pixel puts the ring 2-4 px beyond the rim,
  // where the blurred disc has faded, near enough to follow the skin beside a lid or a lip. On
  // the standard take, against a growth of 2: centroid RMS 0.132 -> 0.128 px, false detections
  // 0.97 -> 0.45 per image, tracked labels within 1.5 mm 99.53 -> 99.61%; on stress seeds 1-3
  // identity swaps 18, 37, 106 -> 8, 6, 4. A ring of one pixel measured better on the standard
  // take (0.123 px, 99.72%) but noisier planes on the stress takes (86 swaps on seed 1).
  int centroid_grow_px = 1;
  int background_ring_px = 2;
  // A pixel's weight is its coverage by the disc, (grey - background) / (plateau - background)
  // with plateau the region's brightest grey (darkest for dark markers), minus weight_floor and
  // clipped to [0, weight_saturation - weight_floor] (see MeasureComponent in
  // marker_detector.cc for why).
  double weight_floor = 0.6;
  double weight_saturation = 0.9;
  // The centre refined on the rim (rim_ellipse_fit.h): an ellipse through the points, along
  // rays, halfway in grey from the marker to the skin beyond it, for where the background beside
  // the marker is not a plane.
  bool rim_fit = true;

  // Grey-level check at the centroid (paper 3.2), in the marker's direction: the bilinear grey
  // at the centroid minus the fitted background there must be at least min_contrast; and the
  // paper's absolute test: a bright marker's grey must be >= min_centre_grey, a dark marker's
  // <= max_centre_grey. 35: retro-reflective markers stand 60-100 grey levels above the skin
  // around them up to 70 deg from face on, while the bright-side pieces of the face's own
  // contours (eyelid creases, the silhouette) stay under ~30 (standard take: 3.8 false detections
  // per image at 35, 10 at 20, for 99.0% and 99.4% recall).
  double min_contrast = 35.0;
  int min_centre_grey = 0;
  int max_centre_grey = 255;
  // Faint and weak together: a detection whose grey at the centroid lies on the skin's side of
  // faint_grey (below it for bright markers, above for dark ones) and whose contrast is under
  // weak_contrast is rejected. Lit skin (an eyelid, a lip) stands 35-60 grey levels above the
  // skin around it, as a marker at 70 deg from face on does; but such a marker stays as bright
  // as a marker (retro-reflection), and the lit skin is only as bright as skin. Off while
  // weak_contrast is 0; CalibrateFaintWeak (faint_detections.h) sets both from a frame's markers.
  double faint_grey = 0.0;
  double weak_contrast = 0.0;

  // Roundness = sqrt(lambda_min / lambda_max) of the intensity-weighted second moments: 1 for a
  // disc, b/a for an ellipse (a disc seen slanted by acos(b/a)). 0.3 keeps discs up to ~72 deg.
  double min_roundness = 0.3;

  // A region that fails the checks as a whole (or is less round than split_below_roundness),
  // stands at least min_contrast + 2 x this above the skin, and holds several markers (two whose
  // images touch, or markers on a lit lip whose edges join them) is measured marker by marker, on
  // each one's core (marker_cores.h): a maximum of the grey levels counts as a marker when it
  // stands at least this many grey levels above the saddle where it meets another, well above
  // the noise on a marker's plateau. Standard take: recall 98.16 -> 98.55% (every marker seen
  // within 45 deg of face on found), centroid RMS 0.0754 -> 0.0763 px (the split markers' own
  // some 0.5 px: partly hidden by each other, or beside a lip). 0: no splitting.
  int split_min_depth = 20;
  // The roundness under which a region that passes as a whole is still split where it holds
  // several cores: two markers side by side measure 0.4-0.5; a single marker that low is seen
  // over 60 deg from face on.
  double split_below_roundness = 0.5;

  // Window mode with the fixed threshold: where the rects that the windows are examined in cover
  // more than this share of the image, the whole image is examined instead and its detections
  // inside the windows kept (the same detections: see DetectInWindows). The rects hold most of a
  // face's edges (the windows' clusters span the face), so that they save less than the pixels
  // they leave out: on the standard take's frames, 44 windows of radius 12, 20 and 30 px cost
  // 287, 287 and 306 us in rects against 313, 313 and 323 us with the whole image examined, and
  // the tracking stage ran at 870 frame-sets/s at 0.5 against 810 at 0.1.
  double window_full_frame_share = 0.5;

  // At most this many candidates (regions within the area bounds) are measured per call, so that
  // an image of pure noise takes bounded time; the result says when the cap was reached.
  int max_candidates = 5000;

  // Throws facecap::Error (kBadInput) naming the field when a value is out of range.
  void Check() const;
};

struct MarkerDetection {
  double x_px = 0;  // Sub-pixel centroid, image coordinates, pixel centres at integers.
  double y_px = 0;
  int area_px = 0;       // Pixel count of the labelled region (ring plus filled interior).
  double roundness = 0;  // sqrt(lambda_min / lambda_max), in (0, 1].
  double contrast = 0;   // Grey at the centroid minus local background, marker's direction.
  double grey = 0;       // Bilinear grey at the centroid.
  // Cut by the image edge: the centre is of the part seen, or of the whole disc where rim_fit
  // saw enough of its rim.
  bool touches_image_border = false;
};

// A search window of the tracking stage: a disc around a predicted position.
struct SearchWindow {
  double x_px = 0;
  double y_px = 0;
  double radius_px = 0;
};

struct MarkerDetectionResult {
  // Every marker once, sorted by y then x (a stable order for a given image).
  std::vector<MarkerDetection> detections;
  // Window mode only, one entry per window: the indices into `detections` of the markers whose
  // centroid lies within the window's disc, nearest to the window centre first. Empty: the window
  // holds no marker. A marker inside two overlapping windows is listed by both, and appears once
  // in `detections`.
  std::vector<std::vector<int>> window_detections;

  int components = 0;                  // Regions labelled (after the fill) in the pixels examined.
  int candidates = 0;                  // Regions within the area bounds that were measured.
  bool candidates_capped = false;      // More than max_candidates: the rest were not measured.
  bool converted_from_colour = false;  // The input had 3 or 4 channels; detected on its grey.
  int gradient_threshold = 0;          // The threshold used (differs from the option: automatic).
  std::vector<std::string> warnings;   // Human-readable notes on the two flags above.
};

// Holds the scratch memory of the passes, so that repeated calls on images of the same size
// allocate nothing. Not thread-safe: one detector per thread.
class MarkerDetector {
 public:
  explicit MarkerDetector(MarkerDetectorOptions options = {});

  const MarkerDetectorOptions& options() const { return options_; }

  // Full frame. `image`: 8-bit, 1, 3 (BGR) or 4 (BGRA) channels. Throws facecap::Error
  // (kBadInput) for an empty image or another pixel type.
  MarkerDetectionResult Detect(const cv::Mat& image);

  // Only inside `windows`. With the fixed threshold the detections are exactly the full-frame
  // detections whose centre lies inside a window (of regions that come within
  // centroid_grow_px + 1 px of the window's disc: every marker does). Windows whose squares
  // overlap or nearly touch are examined together, in the bounding rect of their squares; a
  // region cut by its border is followed in a rect of its own around it until it is whole; every
  // region is measured once. Where those rects would cover more than window_full_frame_share of
  // the image, the whole image is labelled instead and only the regions that reach a window are
  // measured. Throws for a bad image or a window with a non-finite centre or a radius <= 0
  // (naming the window).
  MarkerDetectionResult DetectInWindows(const cv::Mat& image,
                                        const std::vector<SearchWindow>& windows);

  struct Scratch;  // Defined in marker_detector.cc.
  ~MarkerDetector();
  MarkerDetector(MarkerDetector&&) noexcept;
  MarkerDetector& operator=(MarkerDetector&&) noexcept;

 private:
  MarkerDetectorOptions options_;
  std::unique_ptr<Scratch> scratch_;
};

}  // namespace facecap
