// What the viewer's panels say of a region's measures and of a picked grain, as text.
#pragma once

#include <QString>

#include "gui/grain_pick.hpp"
#include "gui/region.hpp"

namespace quicksand::gui {

QString describe(const RegionMeasures& measures);
QString describe(const GrainReport& grain);

}  // namespace quicksand::gui
