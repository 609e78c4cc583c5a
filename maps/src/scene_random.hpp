#pragma once
// The generator's random stream: mt19937_64 with our own uniform and Gaussian transforms, so
// the same seed gives the same bytes on every platform and standard library.
#include <cmath>
#include <cstdint>
#include <random>

namespace planemap::scenes {

class Random {
 public:
  explicit Random(std::uint64_t seed) : engine_(seed) {}
  /// Uniform in [0, 1).
  double uniform() { return static_cast<double>(engine_() >> 11) * (1.0 / 9007199254740992.0); }
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  /// Uniform whole number in [lo, hi].
  int integer(int lo, int hi) { return lo + static_cast<int>(uniform() * (hi - lo + 1)); }
  bool chance(double p) { return uniform() < p; }
  /// Log-uniform in [lo, hi] (lo > 0).
  double logUniform(double lo, double hi) { return lo * std::exp(uniform() * std::log(hi / lo)); }
  double gaussian() {
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    double u1 = uniform();
    while (u1 <= 1e-300) u1 = uniform();
    const double u2 = uniform();
    const double r = std::sqrt(-2.0 * std::log(u1));
    spare_ = r * std::sin(2.0 * M_PI * u2);
    has_spare_ = true;
    return r * std::cos(2.0 * M_PI * u2);
  }
  /// Whole number of samples for an expected count (the fraction decided at random).
  std::size_t count(double expected) {
    const double base = std::floor(expected);
    return static_cast<std::size_t>(base) + (uniform() < expected - base ? 1 : 0);
  }

 private:
  std::mt19937_64 engine_;
  double spare_ = 0.0;
  bool has_spare_ = false;
};

}  // namespace planemap::scenes
