#pragma once
// Inside sim/render only: per-pixel random numbers that are a pure function of a frame seed
// and the pixel's index, so that a frame does not depend on how its rows are split between
// threads.

#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>

namespace rfgrasp::sim::detail {

inline std::uint64_t splitmix64(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

// The standard normal's inverse CDF at 4097 evenly spaced probabilities in [0.5/4096,
// 1 - 0.5/4096], so that a lookup with linear interpolation draws a normal sample from a hash
// in a few nanoseconds (Box-Muller cost a third of the frame). Tails are cut at +-3.5 sigma,
// which lowers the variance by 0.2%.
class NormalTable {
 public:
  NormalTable() {
    for (std::size_t i = 0; i < kSize + 1; ++i) {
      const double p = (static_cast<double>(i) + 0.5) / (kSize + 1);
      double lo = -10.0, hi = 10.0;  // bisection on Phi(x) = p
      for (int it = 0; it < 80; ++it) {
        const double mid = 0.5 * (lo + hi);
        (0.5 * std::erfc(-mid / std::sqrt(2.0)) < p ? lo : hi) = mid;
      }
      table_[i] = static_cast<float>(0.5 * (lo + hi));
    }
  }
  // Uses the low 32 bits of h: 12 for the cell, 20 for the position within it.
  [[nodiscard]] float sample(std::uint64_t h) const {
    const auto cell = static_cast<std::size_t>((h >> 20) & (kSize - 1));
    const float frac = static_cast<float>(h & 0xFFFFF) * (1.0f / 1048576.0f);
    return table_[cell] + frac * (table_[cell + 1] - table_[cell]);
  }

 private:
  static constexpr std::size_t kSize = 4096;
  std::array<float, kSize + 1> table_{};
};

inline const NormalTable& normalTable() {
  static const NormalTable table;
  return table;
}

}  // namespace rfgrasp::sim::detail
