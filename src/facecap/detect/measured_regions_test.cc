#include "facecap/detect/measured_regions.h"

#include <gtest/gtest.h>

#include <map>
#include <random>

namespace facecap {
namespace {

// Calls of a frame's worth of regions, against std::map: keys that collide in the table's low
// bits (raster indices a row apart), more regions than the first table holds (it grows), and
// many frames, so that entries of the frames before never show through.
TEST(MeasuredRegions, FindsWhatWasAddedInTheSameFrameOnly) {
  MeasuredRegions regions;
  std::mt19937 random(7);
  for (int frame = 0; frame < 50; ++frame) {
    regions.Clear();
    std::map<int64_t, std::vector<double>> reference;
    const int count = frame % 5 == 0 ? 900 : 60;
    for (int i = 0; i < count; ++i) {
      const int64_t key = frame % 2 == 0 ? static_cast<int64_t>(random() % 4000) * 640
                                         : static_cast<int64_t>(random() % 307200);
      const int found = regions.Find(key);
      ASSERT_EQ(found >= 0, reference.count(key) == 1) << "frame " << frame << " key " << key;
      if (found >= 0) {
        const auto& expected = reference[key];
        ASSERT_EQ(regions.Of(found).size(), expected.size());
        for (size_t d = 0; d < expected.size(); ++d)
          EXPECT_EQ(regions.Of(found)[d].x_px, expected[d]);
        continue;
      }
      std::vector<MarkerDetection>& detections = regions.detections();
      const int begin = static_cast<int>(detections.size());
      std::vector<double>& expected = reference[key];
      const int held = static_cast<int>(random() % 3);
      for (int d = 0; d < held; ++d) {
        MarkerDetection detection;
        detection.x_px = static_cast<double>(key) + 0.25 * d;
        detections.push_back(detection);
        expected.push_back(detection.x_px);
      }
      regions.Add(key, begin);
    }
  }
}

}  // namespace
}  // namespace facecap
