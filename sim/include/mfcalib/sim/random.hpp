#pragma once
// Counter-based random streams: the stream of item i under seed s depends only on (s, i, purpose),
// never on which thread draws it or in what order, so results are identical for any thread count.
// splitmix64 (Steele, Lea, Flood 2014) mixes the key; draws advance a private counter.
#include <cmath>
#include <cstdint>

namespace mfcalib::sim {

inline std::uint64_t splitmix64(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

class RandomStream {
 public:
  RandomStream(std::uint64_t seed, std::uint64_t item, std::uint64_t purpose = 0)
      : state_(splitmix64(splitmix64(seed ^ 0xA0761D6478BD642Full) ^ splitmix64(item + 0x1234567ull) ^
                          (purpose * 0xE7037ED1A0B428DBull))) {}
  std::uint64_t next() { return splitmix64(state_ += 0x9E3779B97F4A7C15ull); }
  /// Uniform in [0, 1).
  double uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }
  /// Standard normal (Box-Muller; one value per call, the pair's twin is discarded for simplicity).
  double normal() {
    const double u1 = 1.0 - uniform();  // (0, 1]
    const double u2 = uniform();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(6.283185307179586 * u2);
  }

 private:
  std::uint64_t state_;
};

}  // namespace mfcalib::sim
