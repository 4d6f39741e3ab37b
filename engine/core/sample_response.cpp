#include "engine/core/sample_response.hpp"

#include <cassert>
#include <cmath>
#include <cstdint>

#include "engine/core/contact_geometry.hpp"
#include "engine/core/reduce.hpp"

namespace quicksand {

namespace {

// A pair's terms, lanes of pairs at once: the operations of pair_contact and of the modulus in
// the same order (no fused multiply-add, IEEE division and sqrt), so every lane gives the bits a
// pair-by-pair loop gives.
struct ResponseBatch {
  static constexpr int kLanes = 32;
  int size = 0;
  // Inputs: the branch x_j - x_i, R_i + R_j, the tangential spring.
  alignas(64) double bx[kLanes], by[kLanes], bz[kLanes], reach[kLanes];
  alignas(64) double sx[kLanes], sy[kLanes], sz[kLanes];
  // Outputs: f_a b_a and kn b_a^2 b_b^2 / |b|^2 of a touching pair, +0 for one that does not touch
  // (a sum that starts at +0 is never -0, so adding +0 leaves its bits: the loop that adds the lanes
  // needs no branch).
  alignas(64) double stress[3][kLanes];
  alignas(64) double modulus[3][3][kLanes];

  bool full() const { return size == kLanes; }

  void add(const Vec3& b, double r, const Vec3& spring) {
    const int k = size++;
    bx[k] = b.x, by[k] = b.y, bz[k] = b.z, reach[k] = r;
    sx[k] = spring.x, sy[k] = spring.y, sz[k] = spring.z;
  }

  [[gnu::always_inline]] inline void evaluate(double kn, double kt) {
    for (int k = size; k < kLanes; ++k) {  // a pair far apart
      bx[k] = 1.0, by[k] = bz[k] = 0.0, reach[k] = 0.25;
      sx[k] = sy[k] = sz[k] = 0.0;
    }
#pragma omp simd
    for (int k = 0; k < kLanes; ++k) {
      const double b[3] = {bx[k], by[k], bz[k]};
      const double spring[3] = {sx[k], sy[k], sz[k]};
      const double b2 = b[0] * b[0] + b[1] * b[1] + b[2] * b[2];
      const double d = std::sqrt(b2);
      const double overlap = reach[k] - d;
      const bool touching = overlap > 0.0;
      const double inverse = 1.0 / d, normal = kn * overlap;
      for (int a = 0; a < 3; ++a) {
        const double f_b = ((b[a] * inverse) * normal + spring[a] * kt) * b[a];
        stress[a][k] = touching ? f_b : 0.0;
        // A stretch eps_c shortens the branch's c-part by eps_c b_c: the overlap grows by
        // eps_c b_c^2 / |b| and f_a b_a by kn eps_c b_a^2 b_c^2 / |b|^2.
        for (int c = 0; c < 3; ++c) {
          const double m = kn * b[a] * b[a] * b[c] * b[c] / b2;
          modulus[a][c][k] = touching ? m : 0.0;
        }
      }
    }
  }
};

// The map moves the centre, not the wall's plane: the gap shrinks by eps_a gap.
inline void add_walls(const Simulation& s, std::size_t i, ResponseSums& t) {
  const double kn = s.material.kn;
  for_each_wall_contact(s, i, [&](const WallContact& c) {
    const int a = Box::axis(c.wall);
    t.stress[a] += kn * c.overlap * c.gap;
    t.modulus[a][a] += kn * c.gap * c.gap;
  });
}

// Fills a batch with the pairs in order, and after each evaluation adds its lanes to
// their grains, finishing a grain (its walls, then out) once its last pair is in.
[[gnu::always_inline]] inline void responses(const Simulation& s, std::size_t begin, std::size_t end,
                                             ResponseSums* out) {
  const Grains& g = s.grains;
  const auto own = s.contacts().list().own_begin();
  const auto first = s.contacts().first();
  const auto second = s.contacts().second();
  const auto springs = s.contacts().tangential_springs();
  const double kn = s.material.kn, kt = s.material.kt;
  ResponseBatch batch;
  std::size_t i = begin;
  ResponseSums t;
  const auto finish_grains_before = [&](std::int64_t p) {
    for (; i < end && own[i + 1] <= p; ++i) {
      add_walls(s, i, t);
      out[i - begin] = t;
      t = ResponseSums{};
    }
  };
  const std::int64_t last = own[end];
  for (std::int64_t p = own[begin]; p < last;) {
    const std::int64_t batch_first = p;
    batch.size = 0;
    for (; p < last && !batch.full(); ++p) {
      const auto gi = first[p], gj = second[p];
      batch.add(g.position[gj] - g.position[gi], g.radius[gi] + g.radius[gj], springs[p]);
    }
    batch.evaluate(kn, kt);
    for (int k = 0; k < batch.size; ++k) {
      finish_grains_before(batch_first + k);
      for (int a = 0; a < 3; ++a) {
        t.stress[a] += batch.stress[a][k];
        for (int c = 0; c < 3; ++c) t.modulus[a][c] += batch.modulus[a][c][k];
      }
    }
  }
  finish_grains_before(last);
}

using ResponsesFunction = void (*)(const Simulation&, std::size_t, std::size_t, ResponseSums*);

void responses_here(const Simulation& s, std::size_t begin, std::size_t end, ResponseSums* out) {
  responses(s, begin, end, out);
}

#if defined(QUICKSAND_DISPATCH)
[[gnu::target("arch=x86-64-v3")]] void responses_x86_64_v3(const Simulation& s, std::size_t begin,
                                                           std::size_t end, ResponseSums* out) {
  responses(s, begin, end, out);
}

[[gnu::target("arch=x86-64-v4")]] void responses_x86_64_v4(const Simulation& s, std::size_t begin,
                                                           std::size_t end, ResponseSums* out) {
  responses(s, begin, end, out);
}
#endif

ResponsesFunction responses_at(KernelLevel level) {
#if defined(QUICKSAND_DISPATCH)
  if (level == KernelLevel::x86_64_v4) return responses_x86_64_v4;
  if (level == KernelLevel::x86_64_v3) return responses_x86_64_v3;
#endif
  (void)level;
  return responses_here;
}

}  // namespace

void grain_responses(const Simulation& s, std::size_t begin, std::size_t end, ResponseSums* out) {
  assert(end - begin <= kReductionBlock);  // the callers' buffers
  responses_at(s.contacts().kernel_level())(s, begin, end, out);
}

SampleResponse per_volume(const ResponseSums& sum, double volume) {
  SampleResponse out;
  for (int a = 0; a < 3; ++a) {
    out.stress[a] = sum.stress[a] / volume;
    for (int b = 0; b < 3; ++b) out.modulus[a][b] = sum.modulus[a][b] / volume;
  }
  return out;
}

SampleResponse sample_response(const Simulation& s) {
  // Grain by grain, each adding its own pairs in list order: blocks of grains, not of listed
  // pairs, so the sums do not depend on which untouching pairs the list holds (its skin, or when
  // a restart relisted), and a continued run follows the same servo speeds bit for bit.
  const ResponseSums sum = deterministic_block_sum<ResponseSums>(
      s.owned(), s.threaded_from, s.ranks(), [&](std::size_t begin, std::size_t end) {
        ResponseBuffer buffer;
        ResponseSums block;
        add_grain_responses(s, begin, end, buffer, block);
        return block;
      });
  return per_volume(sum, s.box.volume());
}

}  // namespace quicksand
