// The run's time series: one row of measurements every k steps, to series.csv.
#pragma once

#include <array>
#include <filesystem>
#include <fstream>
#include <string>

#include "engine/simulation.hpp"

namespace quicksand {

// Strains are relative to the box at the start of the run (compression positive).
struct Reference {
  std::array<double, 3> length{};
  double volume = 0.0;
};
Reference reference_of(const Box& box);

class SeriesWriter {
 public:
  static constexpr const char* kColumns =
      "step,time,eps_z,eps_v,eps_v_cells,p,q,p_eff,q_eff,u_b,cn,cn_mech,inverted_cells,e_kin,e_contact,"
      "e_pore,max_overlap_ratio,sigma_x_min,sigma_x_max,sigma_y_min,sigma_y_max,sigma_z_min,"
      "sigma_z_max,lx,ly,lz";
  // Appends to an existing series (a restarted run) or starts one with its header.
  SeriesWriter(const std::filesystem::path& path, bool append);
  void write(const Simulation& s, const Reference& ref);

 private:
  std::ofstream out_;
  std::filesystem::path path_;
};

}  // namespace quicksand
