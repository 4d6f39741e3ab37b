// The common benchmark scene shared with the peer engines (dense 5 kPa packing, Kn = Kt = 1e6 N/m,
// mu 0.2, e 0.2, rho 3000, fixed frictionless walls at 0 and L, dt = 1e-7 s, no gravity), run once:
// prints `RESULT {json}` with the timed steps' seconds (set-up excluded). compare_peers.py runs it
// beside LAMMPS, LIGGGHTS and YADE. With --pore-water KW the pore-water constraint (docs/physics.md
// section 3) is built on the prepared packing (pore_build_s: triangulation + partition, which
// setup_s includes) and the timed steps carry it. With --affine STRESS the six walls are servo walls
// holding STRESS under the affine map, as in a sample's compression (docs/physics.md section 6).
// Under `mpiexec -n K` the packing is split among K ranks (engine/parallel/domain.hpp), each
// stepping its share; the timed seconds are the slowest rank's.
#include <omp.h>

#include <CLI/CLI.hpp>
#include <chrono>
#include <iostream>
#include <optional>
#include <stdexcept>
#include <nlohmann/json.hpp>

#include "engine/scene/packing_file.hpp"
#include "engine/core/pore_water_term.hpp"
#include "engine/core/simulation.hpp"
#include "engine/core/stability.hpp"
#ifdef QUICKSAND_HAS_MPI
#include "engine/mpi/mpi_comm.hpp"
#include "engine/parallel/domain.hpp"
#endif

int main(int argc, char** argv) {
#ifdef QUICKSAND_HAS_MPI
  const quicksand::LaunchedRanks launched(&argc, &argv);
  const quicksand::Comm* world = launched.comm();
#else
  if (quicksand::launched_ranks() > 1) {
    std::cerr << "quicksand_bench_run: started on several ranks, but this build has no MPI\n";
    return 2;
  }
#endif
  CLI::App app{"Quicksand on the peers' benchmark scene"};
  std::string packing;
  int steps = 3000, threads = 1;
  bool rolling = false;
  double skin = 0.0, dt = 1e-7;
  double kw = -1.0, cells_per_part = 33.0, affine_stress = 0.0;
  app.add_option("--packing", packing, "packing file (x y z r, header Lx= Ly= Lz=)")->required();
  app.add_option("--steps", steps, "timed steps")->check(CLI::PositiveNumber);
  app.add_option("--threads", threads, "OpenMP threads")->check(CLI::PositiveNumber);
  app.add_flag("--rolling", rolling, "rolling resistance on (beta 0.12, eta 1)");
  app.add_option("--dt", dt, "time step, s (default 1e-7, the peers'; it must be below the scene's limit)")
      ->check(CLI::PositiveNumber);
  app.add_option("--skin", skin, "neighbour-list skin, m (default: the engine's, 0.1 R_min)");
  app.add_option("--pore-water", kw, "pore-water constraint with this Kw (Pa); default: dry")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--cells-per-part", cells_per_part, "Nc of the pore-water partition")
      ->check(CLI::Range(1.0, 1e9));
  app.add_option("--affine", affine_stress,
                 "servo walls holding this stress (Pa) under the affine map, as a compression does; default: fixed walls")
      ->check(CLI::PositiveNumber);
  std::size_t threaded_from = quicksand::kTeamFrom;
  app.add_option("--threaded-from", threaded_from,
                 "grains from which a step's loops run on the team (default: the engine's)");
  CLI11_PARSE(app, argc, argv);
  omp_set_num_threads(threads);
  try {
    quicksand::default_kernel_level();
  } catch (const std::invalid_argument& e) {
    std::cerr << e.what() << "\n";
    return 2;
  }

  const auto t0 = std::chrono::steady_clock::now();
  const quicksand::PackingFile file = quicksand::read_packing(packing);
  if (!file.box) {
    std::cerr << packing << ": the benchmark needs a header with Lx= Ly= Lz=\n";
    return 2;
  }
  quicksand::Simulation sim;
  sim.material = {1e6, 1e6, 0.2, 0.2, rolling ? 0.12 : 0.0, 1.0};
  double r_min = 1e300;
  for (std::size_t k = 0; k < file.grains.size(); ++k) {
    sim.grains.add(static_cast<std::int64_t>(k), file.grains[k].position, file.grains[k].radius, 3000);
    r_min = std::min(r_min, file.grains[k].radius);
  }
  sim.box = quicksand::Box::around({0, 0, 0}, *file.box);
  if (affine_stress > 0.0) {
    for (quicksand::Wall& w : sim.box.walls) {
      w.control = quicksand::WallControl::servo;
      w.target_stress = affine_stress;
    }
    sim.box.servo.max_speed = 0.1;  // m/s: the paper's compression caps at 0.19
  }
  sim.dt = dt;
  sim.threaded_from = threaded_from;
  sim.skin = skin > 0 ? skin : 0.1 * r_min;
  sim.prepare();
  if (affine_stress > 0.0) sim.set_affine(true);
  // After prepare(): the mesh holds the sorted grains' local indices.
  const bool pore = kw >= 0.0;
  quicksand::pore::MeshReport mesh;
  if (pore) {
    sim.force_terms.push_back(quicksand::PoreWaterTerm::build({kw, cells_per_part, 1}, sim.grains, sim.box, &mesh));
    sim.refresh_forces();
  }
  // The peers' fixed dt must be stable here too: the pore stiffness lowers the limit (at Nc = 3
  // below 1e-7 s on the 14000-grain packing), and a blown-up run times nothing.
  const double dt_crit = quicksand::stable_step(sim.grains, sim.material, sim.force_terms_omega2()).dt_crit;
  if (sim.dt > dt_crit) {
    std::cerr << "dt = " << sim.dt << " s is above the stability limit " << dt_crit
              << " s of this scene\n";
    return 2;
  }
  std::size_t ranks = 1, ghosts = 0, rank_bytes = sim.bytes();
  int rebalances = 0;
  quicksand::Simulation* stepped = &sim;
#ifdef QUICKSAND_HAS_MPI
  std::optional<quicksand::Domain> domain;
  if (world) {
    domain.emplace(sim, *world);  // std::invalid_argument for what the ranks do not do yet
    stepped = &domain->local();
    ranks = static_cast<std::size_t>(world->size());
    ghosts = static_cast<std::size_t>(world->sum(static_cast<std::int64_t>(domain->ghosts())));
    rank_bytes = static_cast<std::size_t>(world->max(static_cast<double>(stepped->bytes())));
    world->any(false);  // every rank starts the clock together
  }
#endif
  const auto t1 = std::chrono::steady_clock::now();
  std::int64_t relists = 0;
  for (int s = 0; s < steps; ++s) relists += stepped->advance().relisted;
  const auto t2 = std::chrono::steady_clock::now();
  double loop = std::chrono::duration<double>(t2 - t1).count();
#ifdef QUICKSAND_HAS_MPI
  if (world) {
    loop = world->max(loop);
    rebalances = domain->rebalances();
    if (world->rank() > 0) return 0;
  }
#endif
  const double n = static_cast<double>(sim.grains.size());
  nlohmann::json r;
  r["N"] = sim.grains.size();
  r["steps"] = steps;
  r["threads"] = threads;
  r["ranks"] = ranks;
  r["ghosts_per_rank"] = static_cast<double>(ghosts) / static_cast<double>(ranks);
  r["rebalances"] = rebalances;
  r["threaded_from"] = threaded_from;
  r["kernel"] = quicksand::name(sim.contacts().kernel_level());
  r["rolling"] = rolling;
  r["affine_stress"] = affine_stress;
  r["skin_m"] = sim.skin;
  r["loop_s"] = loop;
  r["dt_crit_s"] = dt_crit;
  r["setup_s"] = std::chrono::duration<double>(t1 - t0).count();
  if (pore) {
    r["pore_kw"] = kw;
    r["pore_cells_per_part"] = cells_per_part;
    r["pore_build_s"] = mesh.triangulation_seconds + mesh.partition_seconds;
    r["pore_triangulation_s"] = mesh.triangulation_seconds;
    r["pore_partition_s"] = mesh.partition_seconds;
    r["pore_cells"] = mesh.n_cells;
    r["pore_parts"] = mesh.n_parts;
    r["pore_inverted_cells"] = quicksand::pore_measures(sim).inverted_cells;
  }
  r["grain_steps_per_s"] = n * steps / loop;
  r["contacts_per_grain"] = 2.0 * stepped->last_report().contacts.touching / n;
  r["listed_pairs_per_grain"] = sim.contacts().listed() / n;
  r["relists"] = relists;
  r["engine_bytes"] = rank_bytes;  // under mpiexec the largest rank's
  r["engine_bytes_per_grain"] = static_cast<double>(rank_bytes * ranks) / n;
  std::cout << "RESULT " << r.dump() << std::endl;
  return 0;
}
