#include "engine/pore/cell_graph.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>

namespace quicksand::pore {

std::vector<Cell> face_neighbours(std::span<const Cell> cells) {
  struct FaceSlot {
    std::int32_t mid, high, slot;  // slot = 4 * cell + corner opposite the face
  };
  std::int32_t n_vertices = 0;
  for (const Cell& c : cells)
    n_vertices = std::max(n_vertices, 1 + *std::max_element(c.begin(), c.end()));

  // Bucket every face by its smallest vertex (a counting sort), then sort the short buckets: linear
  // in the number of cells, where one global sort of 4 n_cells keys would not be.
  std::vector<std::int32_t> begin(static_cast<std::size_t>(n_vertices) + 1, 0);
  auto sorted_face = [&](std::size_t c, int corner) {
    std::array<std::int32_t, 3> f{};
    for (int i = 0, j = 0; i < 4; ++i) {
      if (i != corner) f[j++] = cells[c][i];
    }
    std::sort(f.begin(), f.end());
    return f;
  };
  for (std::size_t c = 0; c < cells.size(); ++c) {
    for (int k = 0; k < 4; ++k) ++begin[sorted_face(c, k)[0] + 1];
  }
  for (std::size_t v = 0; v < static_cast<std::size_t>(n_vertices); ++v) begin[v + 1] += begin[v];
  std::vector<FaceSlot> slots(4 * cells.size());
  std::vector<std::int32_t> fill(begin.begin(), begin.end() - 1);
  for (std::size_t c = 0; c < cells.size(); ++c) {
    for (int k = 0; k < 4; ++k) {
      const auto f = sorted_face(c, k);
      slots[fill[f[0]]++] = {f[1], f[2], static_cast<std::int32_t>(4 * c + k)};
    }
  }

  std::vector<Cell> neighbours(cells.size(), Cell{kHull, kHull, kHull, kHull});
  for (std::size_t v = 0; v < static_cast<std::size_t>(n_vertices); ++v) {
    const auto first = slots.begin() + begin[v], last = slots.begin() + begin[v + 1];
    std::sort(first, last, [](const FaceSlot& a, const FaceSlot& b) {
      return a.mid != b.mid ? a.mid < b.mid
                            : (a.high != b.high ? a.high < b.high : a.slot < b.slot);
    });
    for (auto s = first; s != last;) {
      auto e = s + 1;
      while (e != last && e->mid == s->mid && e->high == s->high) ++e;
      if (e - s > 2) {
        throw std::invalid_argument("pore mesh: the face (" + std::to_string(v) + ", " +
                                    std::to_string(s->mid) + ", " + std::to_string(s->high) +
                                    ") is shared by " + std::to_string(e - s) +
                                    " cells; the cells are not a triangulation");
      }
      if (e - s == 2) {
        neighbours[s->slot / 4][s->slot % 4] = (s + 1)->slot / 4;
        neighbours[(s + 1)->slot / 4][(s + 1)->slot % 4] = s->slot / 4;
      }
      s = e;
    }
  }
  return neighbours;
}

}  // namespace quicksand::pore
