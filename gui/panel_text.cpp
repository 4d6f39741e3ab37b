#include "gui/panel_text.hpp"

#include <QObject>

#include <cmath>

namespace quicksand::gui {
namespace {

QString number(double v) { return QString::number(v, 'g', 6); }
double norm(const std::array<double, 3>& v) { return std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]); }

}  // namespace

QString describe(const RegionMeasures& m) {
  QString text = QObject::tr("p' = %1 Pa\nq' = %2 Pa\nCn = %3, mechanical Cn = %4\n%5 grains, %6 contacts\n"
                             "effective stress (Pa):")
                     .arg(number(m.p_eff)).arg(number(m.q_eff)).arg(number(m.cn)).arg(number(m.cn_mech))
                     .arg(m.grains).arg(m.contacts);
  for (int r = 0; r < 3; ++r)
    text += "\n  " + number(m.stress[3 * r]) + "  " + number(m.stress[3 * r + 1]) + "  " + number(m.stress[3 * r + 2]);
  if (m.water)
    text += QObject::tr("\npore water: mean pressure %1 Pa, volumetric strain %2 (%3 cells)")
                .arg(number(m.water->pore_pressure)).arg(number(m.water->volumetric_strain)).arg(m.water->cells);
  return text;
}

QString describe(const GrainReport& g) {
  QString text = QObject::tr("grain %1\nradius %2 mm\nat (%3, %4, %5) mm\n|velocity| %6 m/s\n")
                     .arg(g.id).arg(number(1e3 * g.radius)).arg(number(1e3 * g.position[0]))
                     .arg(number(1e3 * g.position[1])).arg(number(1e3 * g.position[2])).arg(number(norm(g.velocity)));
  text += g.pore_cells > 0
              ? QObject::tr("pore pressure around it %1 Pa (%2 cells)\n").arg(number(g.pore_pressure)).arg(g.pore_cells)
              : QObject::tr("no pore cells (a dry run)\n");
  text += QObject::tr("%1 contacts (normal, tangential force on it, N):").arg(g.contacts.size());
  for (const GrainContact& c : g.contacts)
    text += "\n  " + (c.wall >= 0 ? QObject::tr("wall %1").arg(c.wall) : QObject::tr("grain %1").arg(c.other)) +
            ": " + number(norm(c.normal_force)) + ", " + number(norm(c.tangential_force));
  return text;
}

}  // namespace quicksand::gui
