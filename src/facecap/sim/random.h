#pragma once

// Seeded randomness for the simulator: identical bytes for the same --seed on every machine.
// std::mt19937_64 is specified bit for bit by the standard, but the standard distributions are
// not (libstdc++'s std::normal_distribution happens to be stable, other libraries differ), so
// the distributions here are written out explicitly.

#include <cstdint>
#include <random>

namespace facecap {

class SimRandom {
 public:
  explicit SimRandom(uint64_t seed) : engine_(seed) {}

  uint64_t Bits() { return engine_(); }
  // Uniform in [0, 1): the top 53 bits of one draw.
  double Uniform() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }
  double Uniform(double low, double high) { return low + (high - low) * Uniform(); }
  // Standard normal by the Box-Muller transform (the second value of each pair is kept).
  double Normal();
  double Normal(double mean, double sigma) { return mean + sigma * Normal(); }

  // A generator for another purpose derived from this one (per camera, per frame), so that
  // adding draws to one stream does not shift the others.
  SimRandom Fork(uint64_t stream) {
    return SimRandom(engine_() ^ (0x9E3779B97F4A7C15ull * (stream + 1)));
  }

 private:
  std::mt19937_64 engine_;
  bool has_spare_ = false;
  double spare_ = 0;
};

// Fast standard normal samples for per-pixel image noise (hundreds of thousands per image, where
// Box-Muller's log and sin would cost a third of the frame time): the inverse normal CDF
// tabulated at 4096 equally likely quantiles, indexed by 12 bits of a draw, five samples per
// 64-bit draw. The samples are exactly normal up to a quantisation of 1/4096 in probability
// (tails end at 3.5 sigma), far below what an 8-bit image resolves.
class PixelNoise {
 public:
  PixelNoise();
  // Fills `count` samples of N(0, 1).
  void Fill(SimRandom& random, float* samples, int count) const;

 private:
  float table_[4096];
};

}  // namespace facecap
