#include "facecap/detect/measured_regions.h"

namespace facecap {

void MeasuredRegions::Clear() {
  regions_.clear();
  detections_.clear();
  if (++generation_ == 0) {  // Wrapped: no slot may look in use.
    for (Slot& slot : slots_) slot.generation = 0;
    generation_ = 1;
  }
}

size_t MeasuredRegions::SlotOf(int64_t key) const {
  // Fibonacci hashing: keys of neighbouring regions differ in their low bits.
  const size_t mask = slots_.size() - 1;
  size_t at = static_cast<size_t>(static_cast<uint64_t>(key) * 0x9E3779B97F4A7C15ull >> 32) & mask;
  while (slots_[at].generation == generation_ && regions_[slots_[at].region].key != key) {
    at = (at + 1) & mask;
  }
  return at;
}

int MeasuredRegions::Find(int64_t key) const {
  if (slots_.empty()) return -1;
  const Slot& slot = slots_[SlotOf(key)];
  return slot.generation == generation_ ? slot.region : -1;
}

int MeasuredRegions::Add(int64_t key, int begin) {
  if (2 * (regions_.size() + 1) > slots_.size()) Grow();
  const int index = static_cast<int>(regions_.size());
  regions_.push_back({key, begin, static_cast<int>(detections_.size())});
  slots_[SlotOf(key)] = {generation_, index};
  return index;
}

void MeasuredRegions::Grow() {
  slots_.assign(slots_.empty() ? 256 : 2 * slots_.size(), Slot{});
  generation_ = 1;
  for (size_t r = 0; r < regions_.size(); ++r)
    slots_[SlotOf(regions_[r].key)] = {generation_, static_cast<int>(r)};
}

}  // namespace facecap
