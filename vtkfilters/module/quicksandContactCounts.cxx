#include "quicksandContactCounts.h"

#include <algorithm>
#include <functional>
#include <unordered_map>

#include "quicksandArrays.h"
#include "vtkAlgorithm.h"
#include "vtkCellData.h"
#include "vtkDataArray.h"
#include "vtkDataSet.h"
#include "vtkSMPTools.h"

namespace quicksand::filters {
namespace {
constexpr vtkIdType unknown_grain = -2;
}

bool ContactIds::Find(vtkAlgorithm* filter, vtkDataSet* contacts, const char* id_i_name,
                      const char* id_j_name, const char* wall_name) {
  vtkCellData* data = contacts->GetCellData();
  const vtkIdType n = contacts->GetNumberOfCells();
  const char* where = "contacts cell data";
  id_i = RequireArray(filter, data, where, id_i_name, 1, n);
  id_j = RequireArray(filter, data, where, id_j_name, 1, n);
  wall = RequireArray(filter, data, where, wall_name, 1, n);
  return id_i && id_j && wall;
}

bool CountContacts(vtkAlgorithm* filter, vtkDataArray* grain_ids, const ContactIds& contacts,
                   GrainContacts& out) {
  const vtkIdType grains = grain_ids->GetNumberOfTuples();
  std::unordered_map<vtkIdType, vtkIdType> index_of;
  index_of.reserve(static_cast<std::size_t>(grains));
  for (vtkIdType g = 0; g < grains; ++g) {
    const auto id = static_cast<vtkIdType>(grain_ids->GetComponent(g, 0));
    if (!index_of.emplace(id, g).second) {
      vtkErrorWithObjectMacro(filter, "Grain id " << id << " appears twice among the grains.");
      return false;
    }
  }

  // The id look-ups are the costly part and run in parallel; the counting below is a scatter
  // of integer increments, done in one serial pass instead of with atomics.
  const vtkIdType n = contacts.id_i->GetNumberOfTuples();
  std::vector<vtkIdType> first(static_cast<std::size_t>(n)), second(static_cast<std::size_t>(n));
  const auto local = [&](double id) {
    const auto found = index_of.find(static_cast<vtkIdType>(id));
    return found == index_of.end() ? unknown_grain : found->second;
  };
  vtkSMPTools::For(0, n, [&](vtkIdType begin, vtkIdType end) {
    for (vtkIdType c = begin; c < end; ++c) {
      first[c] = local(contacts.id_i->GetComponent(c, 0));
      second[c] = IsWallContact(contacts.wall->GetComponent(c, 0))
                      ? -1
                      : local(contacts.id_j->GetComponent(c, 0));
    }
  });

  out.grains.assign(static_cast<std::size_t>(grains), 0);
  out.walls.assign(static_cast<std::size_t>(grains), 0);
  out.mechanical.assign(static_cast<std::size_t>(grains), 0);
  out.rattler.assign(static_cast<std::size_t>(grains), 0);
  for (vtkIdType c = 0; c < n; ++c) {
    if (first[c] == unknown_grain || second[c] == unknown_grain) {
      const bool i_unknown = first[c] == unknown_grain;
      vtkErrorWithObjectMacro(
          filter, "Contact " << c << " names grain "
                             << (i_unknown ? contacts.id_i : contacts.id_j)->GetComponent(c, 0)
                             << ", which is not among the grains' ids.");
      return false;
    }
    if (second[c] < 0) {
      ++out.walls[first[c]];
      continue;
    }
    ++out.grains[first[c]];
    ++out.grains[second[c]];
  }
  for (vtkIdType g = 0; g < grains; ++g) {
    out.rattler[g] = out.grains[g] + out.walls[g] < 2;
  }
  for (vtkIdType c = 0; c < n; ++c) {
    if (second[c] >= 0 && !out.rattler[first[c]] && !out.rattler[second[c]]) {
      ++out.mechanical[first[c]];
      ++out.mechanical[second[c]];
    }
  }
  return true;
}

CoordinationSum& CoordinationSum::operator+=(const CoordinationSum& other) {
  std::transform(value.begin(), value.end(), other.value.begin(), value.begin(), std::plus<>());
  return *this;
}

CoordinationSum GrainTerm(const GrainContacts& counts, vtkIdType grain) {
  CoordinationSum term;
  term.value[CoordinationSum::kGrainContacts] = counts.grains[grain];
  term.value[CoordinationSum::kGrains] = 1.0;
  if (counts.rattler[grain]) {
    term.value[CoordinationSum::kRattlers] = 1.0;
  } else {
    term.value[CoordinationSum::kMechanicalContacts] = counts.mechanical[grain];
    term.value[CoordinationSum::kNonRattlers] = 1.0;
  }
  return term;
}

CoordinationMeasure MeasureCoordination(const CoordinationSum& sum) {
  CoordinationMeasure m;
  const double grains = sum.value[CoordinationSum::kGrains];
  const double rest = sum.value[CoordinationSum::kNonRattlers];
  m.cn = grains > 0.0 ? sum.value[CoordinationSum::kGrainContacts] / grains : 0.0;
  m.cn_mech = rest > 0.0 ? sum.value[CoordinationSum::kMechanicalContacts] / rest : 0.0;
  return m;
}
}  // namespace quicksand::filters
