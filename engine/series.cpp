#include "engine/series.hpp"

#include <stdexcept>

#include "engine/measure.hpp"
#include "engine/pore_stage.hpp"

namespace quicksand {

Reference reference_of(const Box& box) {
  Reference r;
  for (int a = 0; a < 3; ++a) r.length[a] = box.length(a);
  r.volume = box.volume();
  return r;
}

SeriesWriter::SeriesWriter(const std::filesystem::path& path, bool append) : path_(path) {
  const bool has_header = append && std::filesystem::exists(path);
  out_.open(path, append ? std::ios::app : std::ios::trunc);
  if (!out_) throw std::runtime_error(path.string() + ": cannot write the time series");
  out_.precision(12);
  if (!has_header) out_ << kColumns << '\n';
}

void SeriesWriter::write(const Simulation& s, const Reference& ref) {
  const Energies e = energies(s);
  const StressInvariants total = invariants(wall_stress(s.box));
  const StressInvariants effective = invariants(contact_stress(s, true));
  const PoreMeasures pore = pore_measures(s);
  const Coordination cn = coordination(s);
  out_ << s.step << ',' << s.time << ',' << 1.0 - s.box.length(2) / ref.length[2] << ','
       << 1.0 - s.box.volume() / ref.volume << ',' << pore.eps_v_cells << ',' << total.p << ','
       << total.q << ',' << effective.p << ',' << effective.q << ',' << pore.u_b << ',' << cn.cn << ','
       << cn.cn_mech << ',' << pore.inverted_cells << ',' << e.kinetic << ',' << e.contact + e.wall << ','
       << pore.energy << ',' << s.last_report().contacts.max_overlap_ratio;
  for (int w = 0; w < Box::kWalls; ++w) out_ << ',' << s.box.stress(w);
  for (int a = 0; a < 3; ++a) out_ << ',' << s.box.length(a);
  out_ << '\n';
  if (!out_) throw std::runtime_error(path_.string() + ": cannot write the time series");
}

}  // namespace quicksand
