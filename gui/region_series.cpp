#include "gui/region_series.hpp"

#include <cstdio>
#include <fstream>
#include <stdexcept>

namespace quicksand::gui {

std::vector<RegionSeriesRow> region_series(const std::vector<render::SnapshotEntry>& snapshots,
                                           const Region& region,
                                           const std::function<void(std::size_t, std::size_t)>& progress) {
  std::vector<RegionSeriesRow> rows;
  rows.reserve(snapshots.size());
  for (const render::SnapshotEntry& entry : snapshots) {
    const render::SnapshotData snapshot = render::read_snapshot(entry.vtm);
    rows.push_back({snapshot.step, snapshot.time, snapshot.axial_strain, measure_region(snapshot, region),
                    measure_sample(snapshot)});
    if (progress) progress(rows.size(), snapshots.size());
  }
  return rows;
}

void write_region_series(const std::vector<RegionSeriesRow>& rows, const std::filesystem::path& csv) {
  const std::filesystem::path temporary = csv.string() + ".partial";
  {
    std::ofstream out(temporary);
    out << "step,time,eps_z,p_eff,q_eff,sigma_xx,sigma_yy,sigma_zz,cn,cn_mech,grains,contacts,"
           "sample_p_eff,sample_q_eff,sample_cn,sample_cn_mech,pore_pressure,sample_pore_pressure\n";
    char line[512];
    for (const RegionSeriesRow& r : rows) {
      const RegionMeasures &m = r.region, &s = r.sample;
      std::snprintf(line, sizeof line,
                    "%lld,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g\n",
                    r.step, r.time, r.axial_strain, m.p_eff, m.q_eff, m.stress[0], m.stress[4], m.stress[8], m.cn,
                    m.cn_mech, m.grains, m.contacts, s.p_eff, s.q_eff, s.cn, s.cn_mech,
                    m.water ? m.water->pore_pressure : 0.0, s.water ? s.water->pore_pressure : 0.0);
      out << line;
    }
    if (!out) throw std::runtime_error(temporary.string() + ": cannot write the region's series");
  }
  std::filesystem::rename(temporary, csv);
}

}  // namespace quicksand::gui
