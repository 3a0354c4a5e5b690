#pragma once

// The detections of each region measured in one window-mode call (MarkerDetector::
// DetectInWindows), by the region's key (the raster index of its first pixel): a region whole in
// two rects, or followed into rects of its own, is measured once. An open-addressing table over
// one flat list of detections, emptied by a generation count rather than freed: a node-based
// map's allocations for the 50-70 regions of a frame cost as much as their labelling's last pass.

#include <cstdint>
#include <span>
#include <vector>

#include "facecap/detect/marker_detector.h"

namespace facecap {

class MeasuredRegions {
 public:
  // Forgets every region.
  void Clear();

  // The region's index, or -1 when it has not been measured.
  int Find(int64_t key) const;

  // Adds a region whose detections are those appended to detections() from `begin` on (none
  // since: it holds no detection); returns its index.
  int Add(int64_t key, int begin);

  // The flat list that measurements append to.
  std::vector<MarkerDetection>& detections() { return detections_; }

  // The detections of region `index`.
  std::span<const MarkerDetection> Of(int index) const {
    const Region& region = regions_[index];
    return std::span(detections_).subspan(region.begin, region.end - region.begin);
  }

 private:
  struct Region {
    int64_t key = 0;
    int begin = 0, end = 0;
  };
  struct Slot {
    uint32_t generation = 0;  // The slot is in use when it equals generation_.
    int region = 0;
  };
  size_t SlotOf(int64_t key) const;
  void Grow();

  std::vector<Region> regions_;
  std::vector<MarkerDetection> detections_;
  std::vector<Slot> slots_;  // A power of two of them, at most half in use.
  uint32_t generation_ = 1;
};

}  // namespace facecap
