// The scene's random numbers: a seeded 64-bit Mersenne twister with our own mapping to [0, 1), so a
// seed gives the same sample with any standard library; its state is text for checkpoints.
#pragma once

#include <cstdint>
#include <random>
#include <sstream>
#include <string>

namespace quicksand {

class Rng {
 public:
  explicit Rng(std::uint64_t seed = 1) : engine_(seed) {}
  double uniform() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  std::string state() const {
    std::ostringstream s;
    s << engine_;
    return s.str();
  }
  void set_state(const std::string& text) {
    std::istringstream s(text);
    s >> engine_;
    if (!s) throw std::runtime_error("not a random-number generator state");
  }

 private:
  std::mt19937_64 engine_;
};

}  // namespace quicksand
