// Portable, bit-reproducible random numbers for the simulator. The standard
// library's distributions are implementation-defined, so a drive simulated
// with them would differ between standard libraries; everything here is
// computed from raw 64-bit integers with fully specified arithmetic.
#ifndef PGLOC_SIM_RANDOM_H_
#define PGLOC_SIM_RANDOM_H_

#include <cstdint>

namespace pgloc {

// One step of SplitMix64 (Steele, Lea, Flood 2014): advances *state and
// returns the mixed output. Used to seed Rng and to derive seeds.
uint64_t SplitMix64(uint64_t* state);

// A seed for stream `index` of `seed` (e.g. drive i of a suite, or the CAN
// stream of a drive), well mixed so that neighbouring indices are unrelated.
uint64_t DeriveSeed(uint64_t seed, uint64_t index);

// xoshiro256** 1.0 (Blackman, Vigna 2018) with portable uniform and Gaussian
// draws. The Gaussian uses Marsaglia's polar method (only +, *, / , sqrt and
// log), caching the second value of each pair.
class Rng {
 public:
  explicit Rng(uint64_t seed);

  uint64_t NextU64();
  // Uniform in [0, 1) with 53 random bits.
  double Uniform();
  // Uniform in [lo, hi).
  double Uniform(double lo, double hi);
  // Standard normal N(0, 1).
  double Gaussian();
  // N(0, sigma^2).
  double Gaussian(double sigma) { return sigma * Gaussian(); }
  // True with probability p.
  bool Bernoulli(double p) { return Uniform() < p; }
  // Uniform integer in [0, n), unbiased (rejection sampling); 0 if n <= 1.
  uint64_t Below(uint64_t n);

 private:
  uint64_t s_[4];
  bool has_spare_ = false;
  double spare_ = 0.0;
};

}  // namespace pgloc

#endif  // PGLOC_SIM_RANDOM_H_
