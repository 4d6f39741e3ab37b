// Packing files: '#' header/comment lines, then "x y z r" per grain (SI). A header may give the box
// as "Lx=.. Ly=.. Lz=.." (walls at 0 and L), as the peers' benchmark packings do.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "engine/core/vec3.hpp"

namespace quicksand {

struct PackedGrain {
  Vec3 position;
  double radius;
};

struct PackingFile {
  std::vector<PackedGrain> grains;
  std::optional<Vec3> box;  // from the header, if it has one
};

// Throws std::runtime_error naming the file and line on anything it cannot read.
PackingFile read_packing(const std::string& path);

}  // namespace quicksand
