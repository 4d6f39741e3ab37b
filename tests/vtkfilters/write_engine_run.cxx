// Writes an engine run directory (engine_run.hpp: the stirred packing, by the snapshot writer)
// and expected.json with the engine's own measurements of that state, for the ParaView plugin
// test (plugin_test.py) to compare the filters in ParaView against.
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <vector>

#include "engine/core/measure.hpp"
#include "engine_run.hpp"

namespace {

using quicksand::Region;
using quicksand::Simulation;
using quicksand::Vec3;

nlohmann::json vec(const Vec3& v) { return {v.x, v.y, v.z}; }

nlohmann::json stress_of(const Eigen::Matrix3d& sigma) {
  const quicksand::StressInvariants i = quicksand::invariants(sigma);
  return {{"p_eff", i.p}, {"q_eff", i.q}};
}

// Windows as vtkQuicksandWindowMap lays them out (its header): N per axis over the box, each
// L / (N - (N - 1) overlap) long, starting (1 - overlap) of that apart; x fastest.
nlohmann::json window_map(const Simulation& s) {
  const int count[3] = {2, 2, 2};
  const double overlap = 0.25;
  const quicksand::Bounds b = s.box.bounds();
  Vec3 size, stride;
  for (int a = 0; a < 3; ++a) {
    size[a] = (b.hi[a] - b.lo[a]) / (count[a] - (count[a] - 1) * overlap);
    stride[a] = size[a] * (1.0 - overlap);
  }
  std::vector<double> p, q;
  for (int k = 0; k < count[2]; ++k)
    for (int j = 0; j < count[1]; ++j)
      for (int i = 0; i < count[0]; ++i) {
        const Vec3 lo{b.lo.x + i * stride.x, b.lo.y + j * stride.y, b.lo.z + k * stride.z};
        const quicksand::StressInvariants w =
            quicksand::invariants(quicksand::contact_stress(s, Region::box(lo, lo + size)));
        p.push_back(w.p);
        q.push_back(w.q);
      }
  return {{"count", count},
          {"overlap", overlap},
          {"bounds", {b.lo.x, b.hi.x, b.lo.y, b.hi.y, b.lo.z, b.hi.z}},
          {"cells", {{"p_eff", p}, {"q_eff", q}}}};
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::cerr << "usage: write_engine_run <run folder>\n";
    return 1;
  }
  const std::filesystem::path run = argv[1];
  const Simulation s = quicksand::test::stirred_packing();
  quicksand::test::write_run(s, run);
  const Region box = quicksand::test::central_box(s);
  nlohmann::json box_stress = stress_of(quicksand::contact_stress(s, box));
  box_stress["region_volume"] = box.volume();
  const quicksand::Coordination cn = quicksand::coordination(s);
  const nlohmann::json expected = {
      {"tolerance", 1e-9},
      {"box", {{"position", vec(box.lo)}, {"length", vec(box.hi - box.lo)}}},
      {"box_stress", box_stress},
      {"whole_stress", stress_of(quicksand::contact_stress(s, /*with_walls=*/true))},
      {"whole_coordination", {{"cn", cn.cn}, {"cn_mech", cn.cn_mech}}},
      {"window_map", window_map(s)},
  };
  std::ofstream out(run / "expected.json");
  out.precision(17);
  out << expected.dump(2) << "\n";
  if (!out) {
    std::cerr << "cannot write " << run / "expected.json"
              << "\n";
    return 1;
  }
  return 0;
}
