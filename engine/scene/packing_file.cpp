#include "engine/scene/packing_file.hpp"

#include <cmath>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace quicksand {

PackingFile read_packing(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot open the packing file");
  PackingFile out;
  Vec3 box;
  int box_keys = 0;
  std::string line;
  for (int number = 1; std::getline(in, line); ++number) {
    const auto first = line.find_first_not_of(" \t\r");
    if (first == std::string::npos) continue;
    if (line[first] == '#') {
      std::istringstream words(line.substr(first + 1));
      for (std::string w; words >> w;) {
        for (int a = 0; a < 3; ++a) {
          const std::string key = std::string("L") + "xyz"[a] + "=";
          if (w.rfind(key, 0) == 0) {
            box[a] = std::stod(w.substr(key.size()));
            ++box_keys;
          }
        }
      }
      continue;
    }
    std::istringstream fields(line);
    PackedGrain g{};
    std::string extra;
    if (!(fields >> g.position.x >> g.position.y >> g.position.z >> g.radius) || (fields >> extra))
      throw std::runtime_error(path + ":" + std::to_string(number) +
                               ": expected four numbers 'x y z r', got '" + line + "'");
    if (!(g.radius > 0.0) || !std::isfinite(norm2(g.position)))
      throw std::runtime_error(path + ":" + std::to_string(number) +
                               ": expected a finite position and a radius > 0");
    out.grains.push_back(g);
  }
  if (box_keys == 3) out.box = box;
  if (out.grains.empty()) throw std::runtime_error(path + ": no grains in the packing file");
  return out;
}

}  // namespace quicksand
