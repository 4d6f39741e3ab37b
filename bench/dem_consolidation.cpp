// Terzaghi's consolidation of the DEM column itself, on any packing: the drainage test's procedure
// (tests/support/oedometer_consolidation.hpp: the oedometer, the load raised by 10 kPa at once, the
// top drained, Kw = 10 MPa) with the packing, Nc, conductivity and length of the run chosen, so
// that what the lattice column holds to 5% can be measured where rattlers move volume between
// parts (a random packing) and at other Nc:
//   quicksand_dem_consolidation [--packing FILE] [--cells-per-part 8] [--conductivity 4.4e-5]
//                               [--steps 110000] [--out /tmp/quicksand-dem-consolidation]
// Without --packing, the lattice column of the drainage tests (tests/support/lattice_column.hpp).
// It prints M, c_v, H and U against Terzaghi's at T_v = 0.05, 0.2, 0.5 and 1 (those the run
// reaches); the runs stay in OUT-hold, OUT-dry, OUT-sealed and OUT-drained, replaced by each call
// (bench/plot_terzaghi.py OUT draws them).
#include <CLI/CLI.hpp>

#include <cstdint>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <string>

#include "lattice_column.hpp"
#include "oedometer_consolidation.hpp"

int main(int argc, char** argv) {
  CLI::App app{"Terzaghi's consolidation of the DEM column in an oedometer, on any packing"};
  std::string packing, out = "/tmp/quicksand-dem-consolidation";
  int cells_per_part = 8;
  double conductivity = 4.4e-5;
  std::int64_t steps = 110000;
  app.add_option("--packing", packing, "packing file (docs/scenes.md); default: the drainage tests' lattice column")
      ->check(CLI::ExistingFile);
  app.add_option("--cells-per-part", cells_per_part, "Nc")->check(CLI::Range(1, 1000));
  app.add_option("--conductivity", conductivity, "hydraulic conductivity K, m/s")->check(CLI::PositiveNumber);
  app.add_option("--steps", steps, "steps of the sealed and the drained runs")->check(CLI::Range(1000, 100000000));
  app.add_option("--out", out, "prefix of the four run directories");
  CLI11_PARSE(app, argc, argv);
  try {
    if (packing.empty()) {
      packing = out + "-lattice.txt";
      quicksand::test::write_packing(quicksand::test::fcc_column(), packing);
    }
    packing = std::filesystem::absolute(packing).string();  // the scenes in OUT-* name it
    const quicksand::test::Consolidation c =
        quicksand::test::consolidate(packing, out, cells_per_part, conductivity, steps);
    std::printf("%s, Nc = %d, K = %.3g m/s: M = %.4g Pa, c_v = %.4g m^2/s, H = %.4g m\n", packing.c_str(),
                cells_per_part, conductivity, c.modulus, c.cv, c.height);
    for (const double tv : {0.05, 0.2, 0.5, 1.0}) {
      const double u = c.degree_at(tv), terzaghi = quicksand::test::terzaghi_degree(tv);
      if (u < 0.0)
        std::printf("  T_v = %.2f: past the run's end (raise --steps or --conductivity)\n", tv);
      else
        std::printf("  T_v = %.2f: U = %.4f, Terzaghi %.4f, U / U_Terzaghi = %.4f\n", tv, u, terzaghi, u / terzaghi);
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "quicksand_dem_consolidation: %s\n", e.what());
    return 1;
  }
  return 0;
}
