#include "engine/io/checkpoint.hpp"

#include <hdf5.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <stdexcept>
#include <vector>

#include "engine/io/hdf5_file.hpp"

namespace quicksand {
namespace {

using Writer = hdf5::Writer<CheckpointError>;
using Reader = hdf5::Reader<CheckpointError>;
using hdf5::Handle;
using hdf5::silence_hdf5;

// Drainage (docs/run_directory.md): the group pore_water/drainage, absent for undrained parts.
void write_drainage(Writer& w, const PoreWaterRecord& pw) {
  const pore::FlowNetwork& n = pw.network;
  std::vector<std::int32_t> pairs, outlet_parts;
  std::vector<double> pair_conductance, outlet_conductance, outlet_supply;
  for (const pore::FlowNetwork::Pair& e : n.pairs) {
    pairs.insert(pairs.end(), {e.p, e.q});
    pair_conductance.push_back(e.conductance);
  }
  for (const pore::FlowNetwork::Outlet& o : n.outlets) {
    outlet_parts.push_back(o.part);
    outlet_conductance.push_back(o.conductance);
    outlet_supply.push_back(o.supply);
  }
  w.group("pore_water/drainage");
  w.attribute("pore_water/drainage/hydraulic_conductivity", pw.hydraulic_conductivity);
  w.attribute("pore_water/drainage/drained_walls", std::int64_t{pw.drained_walls});
  w.attribute("pore_water/drainage/drained", pw.drained);
  w.dataset("pore_water/drainage/pairs", H5T_NATIVE_INT32, pairs.data(), n.pairs.size(), 2);
  w.doubles("pore_water/drainage/pair_conductance", pair_conductance);
  w.dataset("pore_water/drainage/outlet_parts", H5T_NATIVE_INT32, outlet_parts.data(), outlet_parts.size(), 0);
  w.doubles("pore_water/drainage/outlet_conductance", outlet_conductance);
  w.doubles("pore_water/drainage/outlet_supply", outlet_supply);
  w.doubles("pore_water/drainage/drain_pressure", {pw.drain_pressure.begin(), pw.drain_pressure.end()});
  w.doubles("pore_water/drainage/water", pw.water);
}

}  // namespace

CheckpointRows rows_of(const Comm& ranks, const SavedState& part) {
  const std::vector<std::uint64_t> counts =
      all_gather(ranks, std::vector<std::uint64_t>{part.grains.size(), part.springs.size()});
  CheckpointRows rows;
  for (int r = 0; r < ranks.size(); ++r) {
    if (r < ranks.rank()) {
      rows.grains.first += counts[2 * r];
      rows.springs.first += counts[2 * r + 1];
    }
    rows.grains.total += counts[2 * r];
    rows.springs.total += counts[2 * r + 1];
  }
  return rows;
}

void write_checkpoint(const std::string& path, const SavedState& saved, const hdf5::Collective* collective,
                      const CheckpointRows* rows) {
  // The rows this process holds of the grains' and the springs' datasets (null: all of them).
  const hdf5::RowPart grain_rows = rows ? hdf5::RowPart{rows->grains.first, saved.grains.size(), rows->grains.total}
                                        : hdf5::RowPart{};
  const hdf5::RowPart spring_rows =
      rows ? hdf5::RowPart{rows->springs.first, saved.springs.size(), rows->springs.total} : hdf5::RowPart{};
  const hdf5::RowPart* gr = rows ? &grain_rows : nullptr;
  const hdf5::RowPart* sr = rows ? &spring_rows : nullptr;
  hdf5::write_sealed<CheckpointError>(path, [&](Writer& w) {
    w.attribute("format", std::string("quicksand-checkpoint"));
    w.attribute("version", std::int64_t{kCheckpointVersion});
    w.attribute("step", saved.step);
    w.attribute("time", saved.time);
    w.attribute("dt", saved.dt);
    w.attribute("skin", saved.skin);
    w.attribute("wall_work", saved.wall_work);
    w.attribute("damping", saved.damping);
    w.attribute("affine", std::int64_t{saved.box.affine ? 1 : 0});  // how the stored wall forces were made
    w.attribute("rng_state", saved.rng_state);
    w.attribute("stage_start_step", saved.stage.start_step);
    w.attribute("stage_energy_reference", saved.stage.energy_reference);
    w.attribute("stage_cycle", saved.cycle.cycle);
    w.attribute("stage_cycle_strain_low", saved.cycle.strain_low);
    w.attribute("stage_cycle_strain_high", saved.cycle.strain_high);
    const Material& m = saved.material;
    w.doubles("material", {m.kn, m.kt, m.mu, m.restitution, m.rolling_stiffness, m.rolling_friction});

    const Grains& g = saved.grains;
    w.group("grains");
    w.ints("grains/id", g.id, gr);
    w.vec3s("grains/position", g.position, gr);
    w.vec3s("grains/velocity", g.velocity, gr);
    w.vec3s("grains/angular_velocity", g.angular_velocity, gr);
    w.vec3s("grains/force", g.force, gr);
    w.vec3s("grains/torque", g.torque, gr);
    w.doubles("grains/radius", g.radius, gr);
    w.doubles("grains/inv_mass", g.inv_mass, gr);
    w.doubles("grains/inv_inertia", g.inv_inertia, gr);

    std::vector<std::int64_t> id_i, id_j;
    std::vector<Vec3> tangential, rolling;
    for (const SpringRecord& r : saved.springs) {
      id_i.push_back(r.id_i);
      id_j.push_back(r.id_j);
      tangential.push_back(r.springs.tangential);
      rolling.push_back(r.springs.rolling);
    }
    w.group("contacts");
    w.ints("contacts/id_i", id_i, sr);
    w.ints("contacts/id_j", id_j, sr);
    w.vec3s("contacts/tangential_spring", tangential, sr);
    w.vec3s("contacts/rolling_spring", rolling, sr);

    std::vector<std::int64_t> control, contacts;
    std::vector<double> position, speed, target, force, elastic;
    for (const Wall& wall : saved.box.walls) {
      control.push_back(static_cast<std::int64_t>(wall.control));
      contacts.push_back(wall.contacts);
      position.push_back(wall.position);
      speed.push_back(wall.inward_speed);
      target.push_back(wall.target_stress);
      force.push_back(wall.force);
      elastic.push_back(wall.elastic_force);
    }
    w.group("walls");
    w.ints("walls/control", control);
    w.ints("walls/contacts", contacts);
    w.doubles("walls/position", position);
    w.doubles("walls/inward_speed", speed);
    w.doubles("walls/target_stress", target);
    w.doubles("walls/force", force);
    w.doubles("walls/elastic_force", elastic);
    w.doubles("walls/servo", {saved.box.servo.gain, saved.box.servo.max_speed});
    const auto& ref = saved.box.reference_length;
    w.doubles("walls/reference_length", {ref[0], ref[1], ref[2]});

    if (saved.pore_water) {
      const PoreWaterRecord& pw = *saved.pore_water;
      const pore::PoreMesh& mesh = pw.mesh;
      w.group("pore_water");
      w.dataset("pore_water/cells", H5T_NATIVE_INT32, mesh.cells.data(), mesh.cells.size(), 4);
      w.dataset("pore_water/part", H5T_NATIVE_INT32, mesh.part.data(), mesh.part.size(), 0);
      w.doubles("pore_water/reference_volume", mesh.reference_volume);
      w.attribute("pore_water/n_parts", std::int64_t{mesh.n_parts});
      w.attribute("pore_water/kw", pw.kw);
      w.attribute("pore_water/cells_per_part", pw.cells_per_part);
      w.attribute("pore_water/seed", std::int64_t{pw.seed});
      w.attribute("pore_water/stiffness_over_mass", pw.stiffness_over_mass);
      w.attribute("pore_water/boundary_layer", std::int64_t{pw.layer_reference_volume.has_value()});
      w.attribute("pore_water/layer_reference_volume", pw.layer_reference_volume.value_or(0.0));
      w.attribute("pore_water/wall_cells_in_layer", std::int64_t{pw.wall_cells_in_layer});
      w.attribute("pore_water/inverted_at_build", static_cast<std::int64_t>(pw.inverted_at_build.value_or(0)));
      w.attribute("pore_water/initial_water", pw.initial_water.value_or(0.0));
      if (!pw.remesh_steps.empty()) w.ints("pore_water/remesh_steps", pw.remesh_steps);
      if (pw.hydraulic_conductivity > 0.0) write_drainage(w, pw);
    }
  }, collective);
}

namespace {

// What the checkpoints written since remeshing keep of the mesh's history (absent before).
void read_remesh_history(Reader& r, PoreWaterRecord& pw, long long n_cells) {
  if (r.has_attribute("pore_water/inverted_at_build")) {
    const std::int64_t inverted = r.integer("pore_water/inverted_at_build");
    if (inverted < 0 || inverted > n_cells)
      r.fail("pore_water/inverted_at_build", "a number of cells between 0 and " + std::to_string(n_cells));
    pw.inverted_at_build = static_cast<std::size_t>(inverted);
  }
  if (r.has_attribute("pore_water/initial_water")) {
    pw.initial_water = r.number("pore_water/initial_water");
    if (!(*pw.initial_water > 0.0) || !std::isfinite(*pw.initial_water))
      r.fail("pore_water/initial_water", "a finite volume of water > 0 (m^3)");
  }
  if (r.has_dataset("pore_water/remesh_steps")) {
    pw.remesh_steps = r.ints("pore_water/remesh_steps", -1);
    if (pw.remesh_steps.empty() || !std::is_sorted(pw.remesh_steps.begin(), pw.remesh_steps.end()) ||
        pw.remesh_steps.front() < 0)
      r.fail("pore_water/remesh_steps", "one or more ascending steps >= 0");
  }
}

// The drainage group of pore_water (write_drainage), checked against the mesh's parts.
void read_drainage(Reader& r, PoreWaterRecord& pw) {
  const std::string g = "pore_water/drainage/";
  const std::int64_t parts = pw.mesh.n_parts + (pw.layer_reference_volume ? 1 : 0);
  pw.hydraulic_conductivity = r.number(g + "hydraulic_conductivity");
  if (!(pw.hydraulic_conductivity > 0.0) || !std::isfinite(pw.hydraulic_conductivity))
    r.fail(g + "hydraulic_conductivity", "a finite conductivity > 0 (m/s)");
  const std::int64_t walls = r.integer(g + "drained_walls");
  if (walls < 0 || walls >= 64) r.fail(g + "drained_walls", "a set of the six walls (bits 0-5)");
  pw.drained_walls = static_cast<std::uint8_t>(walls);
  pw.drained = r.number(g + "drained");
  const auto pairs = r.dataset<std::int32_t>(g + "pairs", H5T_NATIVE_INT32, -1, 2, 2);
  const auto pair_conductance = r.doubles(g + "pair_conductance", static_cast<long long>(pairs.size() / 2));
  const auto outlets = r.dataset<std::int32_t>(g + "outlet_parts", H5T_NATIVE_INT32, -1, 0, 1);
  const auto outlet_conductance = r.doubles(g + "outlet_conductance", static_cast<long long>(outlets.size()));
  // Checkpoints before drained walls had given pressures drained at u = 0 and store neither.
  const auto outlet_supply = r.has_dataset(g + "outlet_supply")
                                 ? r.doubles(g + "outlet_supply", static_cast<long long>(outlets.size()))
                                 : std::vector<double>(outlets.size(), 0.0);
  if (r.has_dataset(g + "drain_pressure")) {
    const auto pressure = r.doubles(g + "drain_pressure", 6);
    std::copy(pressure.begin(), pressure.end(), pw.drain_pressure.begin());
  }
  pw.water = r.doubles(g + "water", parts);
  auto positive = [](double c) { return c > 0.0 && std::isfinite(c); };
  for (std::size_t k = 0; k < pair_conductance.size(); ++k) {
    const std::int32_t p = pairs[2 * k], q = pairs[2 * k + 1];
    if (p < 0 || q <= p || q >= parts || !positive(pair_conductance[k]))
      r.fail(g + "pairs", "pairs p < q of the mesh's parts with conductances > 0");
    pw.network.pairs.push_back({p, q, pair_conductance[k]});
  }
  for (std::size_t k = 0; k < outlets.size(); ++k) {
    if (outlets[k] < 0 || outlets[k] >= parts || !positive(outlet_conductance[k]))
      r.fail(g + "outlet_parts", "parts of the mesh with conductances > 0");
    if (!std::isfinite(outlet_supply[k])) r.fail(g + "outlet_supply", "finite flows (m^3/s)");
    pw.network.outlets.push_back({outlets[k], outlet_conductance[k], outlet_supply[k]});
  }
  for (const double u : pw.drain_pressure)
    if (!std::isfinite(u)) r.fail(g + "drain_pressure", "six finite pressures (Pa)");
  for (const double w : pw.water)
    if (!std::isfinite(w)) r.fail(g + "water", "finite water volumes (m^3)");
  if (!std::isfinite(pw.drained)) r.fail(g + "drained", "a finite volume (m^3)");
}

SavedState read_verified(const std::string& path) {
  silence_hdf5();
  if (!std::filesystem::exists(path)) throw CheckpointError(path + ": no such checkpoint file");
  if (H5Fis_hdf5(path.c_str()) <= 0) throw CheckpointError(path + ": not an HDF5 file (corrupt or truncated checkpoint)");
  Handle file(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose);
  if (!file.ok()) throw CheckpointError(path + ": cannot open the checkpoint (corrupt?)");
  Reader r{path, file};
  if (r.text("format") != "quicksand-checkpoint") r.fail("format", "'quicksand-checkpoint'");
  const std::int64_t version = r.integer("version");
  if (version != kCheckpointVersion)
    r.fail("version", "version " + std::to_string(kCheckpointVersion) + ", got " +
                          std::to_string(version) +
                          (version < kCheckpointVersion ? " (written by an older Quicksand, before "
                                                          "checkpoints carried digests)" : ""));
  r.verify_digests();
  SavedState s;
  s.step = r.integer("step");
  s.time = r.number("time");
  s.dt = r.number("dt");
  s.skin = r.number("skin");
  s.wall_work = r.number("wall_work");
  s.damping = r.number("damping");
  const double affine = static_cast<double>(r.integer("affine"));
  s.rng_state = r.text("rng_state");
  s.stage.start_step = r.integer("stage_start_step");
  s.stage.energy_reference = r.number("stage_energy_reference");
  if (s.stage.start_step < 0 || s.stage.start_step > s.step)
    r.fail("stage_start_step", "a step between 0 and the checkpoint's step " + std::to_string(s.step));
  // Checkpoints from before cyclic loading have no cycle: they were never in one.
  if (r.has_attribute("stage_cycle")) {
    s.cycle = {r.integer("stage_cycle"), r.number("stage_cycle_strain_low"), r.number("stage_cycle_strain_high")};
    if (s.cycle.cycle < -1) r.fail("stage_cycle", "a cycle number >= -1");
  }
  const auto m = r.doubles("material", 6);
  s.material = {m[0], m[1], m[2], m[3], m[4], m[5]};

  Grains& g = s.grains;
  g.id = r.ints("grains/id", -1);
  const long long n = static_cast<long long>(g.id.size());
  g.position = r.vec3s("grains/position", n);
  g.velocity = r.vec3s("grains/velocity", n);
  g.angular_velocity = r.vec3s("grains/angular_velocity", n);
  g.force = r.vec3s("grains/force", n);
  g.torque = r.vec3s("grains/torque", n);
  g.radius = r.doubles("grains/radius", n);
  g.inv_mass = r.doubles("grains/inv_mass", n);
  g.inv_inertia = r.doubles("grains/inv_inertia", n);
  for (long long i = 0; i < n; ++i)
    if (!(g.radius[i] > 0.0) || !std::isfinite(norm2(g.position[i])))
      r.fail("grains", "finite positions and radii > 0 (grain " + std::to_string(g.id[i]) + ")");

  const auto id_i = r.ints("contacts/id_i", -1);
  const long long m_contacts = static_cast<long long>(id_i.size());
  const auto id_j = r.ints("contacts/id_j", m_contacts);
  const auto tangential = r.vec3s("contacts/tangential_spring", m_contacts);
  const auto rolling = r.vec3s("contacts/rolling_spring", m_contacts);
  for (long long k = 0; k < m_contacts; ++k)
    s.springs.push_back({id_i[k], id_j[k], {tangential[k], rolling[k]}});

  const auto control = r.ints("walls/control", kWalls);
  const auto contacts = r.ints("walls/contacts", kWalls);
  const auto position = r.doubles("walls/position", kWalls);
  const auto speed = r.doubles("walls/inward_speed", kWalls);
  const auto target = r.doubles("walls/target_stress", kWalls);
  const auto force = r.doubles("walls/force", kWalls);
  const auto elastic = r.doubles("walls/elastic_force", kWalls);
  const auto servo = r.doubles("walls/servo", 2);
  for (int w = 0; w < kWalls; ++w) {
    if (control[w] < 0 || control[w] > 3)
      r.fail("walls/control", "0 (fixed), 1 (velocity), 2 (servo) or 3 (constant_volume)");
    s.box.walls[w] = {static_cast<WallControl>(control[w]), position[w], speed[w], target[w],
                      force[w], elastic[w], contacts[w]};
  }
  s.box.servo = {servo[0], servo[1]};
  const auto reference = r.doubles("walls/reference_length", 3);
  for (int a = 0; a < 3; ++a) s.box.reference_length[a] = reference[a];
  if (affine != 0.0 && affine != 1.0) r.fail("affine", "0 or 1");
  s.box.affine = affine == 1.0;

  // A checkpoint without the group comes from a dry run.
  if (H5Lexists(file, "pore_water", H5P_DEFAULT) > 0) {
    PoreWaterRecord pw;
    auto cells = r.dataset<pore::Cell>("pore_water/cells", H5T_NATIVE_INT32, -1, 4, 1);
    const long long n_cells = static_cast<long long>(cells.size());
    auto part = r.dataset<std::int32_t>("pore_water/part", H5T_NATIVE_INT32, n_cells, 0, 1);
    auto volume = r.doubles("pore_water/reference_volume", n_cells);
    const std::int64_t n_parts = r.integer("pore_water/n_parts");
    if (n_parts < 1 || n_parts > n_cells)
      r.fail("pore_water/n_parts", "between 1 and the number of cells");
    try {
      pw.mesh = pore::make_pore_mesh(std::move(cells), std::move(part), std::move(volume),
                                     static_cast<std::int32_t>(n_parts), g.size());
    } catch (const std::invalid_argument& e) {
      r.fail("pore_water", std::string("a valid pore mesh (") + e.what() + ")");
    }
    const std::int64_t layer = r.integer("pore_water/boundary_layer");
    if (layer != 0 && layer != 1) r.fail("pore_water/boundary_layer", "0 (hull-only mesh) or 1");
    if (layer) {
      pw.layer_reference_volume = r.number("pore_water/layer_reference_volume");
      if (!(*pw.layer_reference_volume > 0.0) || !std::isfinite(*pw.layer_reference_volume))
        r.fail("pore_water/layer_reference_volume", "a finite boundary-layer volume > 0 (m^3)");
    }
    // Absent in the checkpoints written before the option: their wall cells are in parts.
    if (r.has_attribute("pore_water/wall_cells_in_layer")) {
      const std::int64_t walls = r.integer("pore_water/wall_cells_in_layer");
      if (walls != 0 && walls != 1) r.fail("pore_water/wall_cells_in_layer", "0 (in parts) or 1 (in the layer)");
      pw.wall_cells_in_layer = walls == 1;
    }
    pw.kw = r.number("pore_water/kw");
    pw.cells_per_part = r.number("pore_water/cells_per_part");
    const std::int64_t seed = r.integer("pore_water/seed");
    if (seed < 0 || seed > std::numeric_limits<int>::max())
      r.fail("pore_water/seed", "a METIS seed");
    pw.seed = static_cast<int>(seed);
    pw.stiffness_over_mass = r.number("pore_water/stiffness_over_mass");
    for (const double v : {pw.kw, pw.stiffness_over_mass})
      if (!(v >= 0.0) || !std::isfinite(v))
        r.fail("pore_water", "a finite kw >= 0 and stiffness_over_mass >= 0");
    read_remesh_history(r, pw, n_cells);
    if (H5Lexists(file, "pore_water/drainage", H5P_DEFAULT) > 0) read_drainage(r, pw);
    s.pore_water = std::move(pw);
  }
  return s;
}

}  // namespace

SavedState read_checkpoint(const std::string& path) {
  try {
    return read_verified(path);
  } catch (const std::length_error&) {  // an extent no file of this size holds
    throw CheckpointError(path + ": a dataset's dimensions exceed what the file holds (corrupt)");
  } catch (const std::bad_alloc&) {
    throw CheckpointError(path + ": a dataset's dimensions exceed the memory (corrupt?)");
  }
}

}  // namespace quicksand
