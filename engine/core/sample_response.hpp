// The whole sample's contact stress and affine stiffness along the axes (SampleResponse, walls.hpp),
// which the servo walls of an affine step hold (docs/physics.md section 6). A step's team makes it
// beside the forces (Simulation::drift_and_forces); a step that relisted and the at-rest check make
// it on their own (sample_response); both sum the same per-grain terms in the same fixed blocks, so
// they give the same bits.
#pragma once

#include <array>
#include <cstddef>

#include "engine/core/reduce.hpp"
#include "engine/core/simulation.hpp"

namespace quicksand {

// The sums behind SampleResponse (before the division by the box's volume): a grain's own pairs
// in list order, then its walls.
struct ResponseSums {
  std::array<double, 3> stress{};
  std::array<std::array<double, 3>, 3> modulus{};
  ResponseSums& operator+=(const ResponseSums& o) {
    for (int a = 0; a < 3; ++a) {
      stress[a] += o.stress[a];
      for (int b = 0; b < 3; ++b) modulus[a][b] += o.modulus[a][b];
    }
    return *this;
  }
  void add(const ResponseSums& grain) { *this += grain; }
};

// Grains [begin, end) one by one, in order, at most kReductionBlock of them: out[k] is grain
// begin + k's share. The pair loop runs in SIMD at the contacts' kernel level (kernel_level.hpp).
void grain_responses(const Simulation& s, std::size_t begin, std::size_t end, ResponseSums* out);

// The same grains' shares given to sink.add in order (a ResponseSums, or a TeamBlockSums head),
// made in `buffer`.
using ResponseBuffer = std::array<ResponseSums, kReductionBlock>;
template <class Sink>
void add_grain_responses(const Simulation& s, std::size_t begin, std::size_t end, ResponseBuffer& buffer,
                         Sink& sink) {
  grain_responses(s, begin, end, buffer.data());
  for (std::size_t i = begin; i < end; ++i) sink.add(buffer[i - begin]);
}

SampleResponse per_volume(const ResponseSums& sum, double volume);

SampleResponse sample_response(const Simulation& s);

}  // namespace quicksand
