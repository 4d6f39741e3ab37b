// The region's measures over every snapshot of a run, beside the whole sample's (the viewer's
// region chart), and that series as CSV.
#pragma once

#include <cstddef>
#include <filesystem>
#include <functional>
#include <vector>

#include "gui/region.hpp"
#include "render/run_reader.hpp"

namespace quicksand::gui {

struct RegionSeriesRow {
  long long step = 0;
  double time = 0.0, axial_strain = 0.0;
  RegionMeasures region, sample;
};

// Reads each snapshot in turn (one at a time in memory); `progress(done, total)` after each.
// Throws RunReadError naming the file when a snapshot cannot be read or lacks an array.
std::vector<RegionSeriesRow> region_series(const std::vector<render::SnapshotEntry>& snapshots,
                                           const Region& region,
                                           const std::function<void(std::size_t, std::size_t)>& progress = {});

// One row per snapshot: step, time, eps_z, then the region's p_eff, q_eff, sigma_xx .. sigma_zz,
// cn, cn_mech, grains, contacts, then the whole sample's p_eff, q_eff, cn, cn_mech, then the mean
// pore pressure of the region's cells and of all cells (0 when dry); 17 significant digits. Written under a temporary name and renamed; throws std::runtime_error naming the file.
void write_region_series(const std::vector<RegionSeriesRow>& rows, const std::filesystem::path& csv);

}  // namespace quicksand::gui
