// A distributed step gives the bits of one process (engine/parallel/domain.hpp): run under
// `mpiexec -n K` (tests/CMakeLists.txt runs K = 1 to 4), every rank steps the same scene both as one
// process and as its share of K ranks, gathers the shares and compares every grain's state, every
// spring and the walls bit for bit.
#include <gtest/gtest.h>
#include <omp.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include <hdf5.h>

#include <filesystem>
#include <fstream>
#include <iterator>

#include "engine/core/measure.hpp"
#include "engine/io/series.hpp"
#include "engine/core/saved_state.hpp"
#include "engine/io/checkpoint.hpp"
#include "engine/io/hdf5_file.hpp"
#include "engine/core/pore_water_term.hpp"
#include "engine/core/simulation.hpp"
#include "engine/core/stability.hpp"
#include "engine/mpi/mpi_comm.hpp"
#include "engine/mpi/mpi_files.hpp"
#include "engine/parallel/domain.hpp"
#include "engine_test_support.hpp"

namespace quicksand {
namespace {

int expected_ranks = 0;  // --ranks=K: the test fails unless it runs on K ranks

const MpiComm& world() {
  static const MpiComm comm;
  return comm;
}

template <class T>
bool same_bits(const std::vector<T>& a, const std::vector<T>& b) {
  return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0);
}

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof(double)) == 0; }

void expect_same_state(const Simulation& one, const Domain& domain, const std::string& what) {
  const Grains g = domain.gather_grains();
  EXPECT_EQ(g.id, one.grains.id) << what;
  EXPECT_TRUE(same_bits(g.position, one.grains.position)) << what << ": positions";
  EXPECT_TRUE(same_bits(g.velocity, one.grains.velocity)) << what << ": velocities";
  EXPECT_TRUE(same_bits(g.angular_velocity, one.grains.angular_velocity)) << what << ": spins";
  EXPECT_TRUE(same_bits(g.force, one.grains.force)) << what << ": forces";
  EXPECT_TRUE(same_bits(g.torque, one.grains.torque)) << what << ": torques";
  const std::vector<SpringRecord> springs = domain.gather_springs(), expected = one.contacts().records(one.grains);
  EXPECT_TRUE(same_bits(springs, expected)) << what << ": springs (" << springs.size() << " against " << expected.size() << ")";
  const Simulation& local = domain.local();
  for (int w = 0; w < kWalls; ++w) {
    EXPECT_TRUE(same_bits(local.box.walls[w].position, one.box.walls[w].position)) << what << ": wall " << w;
    EXPECT_TRUE(same_bits(local.box.walls[w].force, one.box.walls[w].force)) << what << ": wall force " << w;
    EXPECT_TRUE(same_bits(local.box.walls[w].inward_speed, one.box.walls[w].inward_speed)) << what << ": wall speed " << w;
    EXPECT_EQ(local.box.walls[w].contacts, one.box.walls[w].contacts) << what << ": wall contacts " << w;
  }
  EXPECT_TRUE(same_bits(local.wall_work, one.wall_work)) << what << ": the walls' work";
  EXPECT_EQ(local.step, one.step) << what;
  // What the run loop's checks measure on the ranks' shares (sums over every rank's own grains).
  const Energies a = energies(one), b = energies(local);
  EXPECT_TRUE(same_bits(a.kinetic, b.kinetic) && same_bits(a.contact, b.contact) && same_bits(a.wall, b.wall) &&
              same_bits(a.force_terms, b.force_terms))
      << what << ": energies " << a.total() << " against " << b.total();
  EXPECT_TRUE(same_bits(skeleton_kinetic_energy(one), skeleton_kinetic_energy(local))) << what;
  EXPECT_TRUE(same_bits(unbalanced_force_ratio(one), unbalanced_force_ratio(local))) << what;
  // A series row measured on the shares (the stresses, the coordination with the ghosts' rattlers,
  // the largest overlap, the pore water's measures): the whole sample's, column by column.
  const SeriesRow row_one = measure_row(one), row_local = measure_row(local);
  for (std::size_t k = 0; k < row_one.size(); ++k)
    EXPECT_TRUE(same_bits(row_one[k], row_local[k]))
        << what << ": series column " << kSeriesColumns[k].name << " " << row_one[k] << " against " << row_local[k];
  // A cyclic stage's p' at its checks: the stress tensor, walls included, over the shares.
  for (const bool walls : {true, false}) {
    const Eigen::Matrix3d sigma_one = contact_stress(one, walls), sigma_local = contact_stress(local, walls);
    EXPECT_EQ(std::memcmp(sigma_one.data(), sigma_local.data(), sizeof(double) * 9), 0)
        << what << ": contact stress" << (walls ? " with walls" : "") << "\n" << sigma_one << "\nagainst\n" << sigma_local;
  }
}

// The packing of tests/data with friction, rolling resistance, random velocities and spins, the
// top wall servo-controlled at 5 kPa; `first` grains of it (all if 0), the box and the centres
// stretched by `spread` (1: the packing as it is).
Simulation packing(std::size_t first = 0, double speed = 0.3, double spread = 1.0) {
  Simulation s;
  s.threaded_from = 0;  // thread every loop when a test asks for threads
  test::load_packing(s, test::paper_material(/*mu=*/0.2, /*e=*/0.2, /*beta=*/0.12), 0.3);
  Grains kept;
  for (std::size_t i = 0; i < (first ? first : s.grains.size()); ++i)
    kept.add(s.grains.id[i], spread * s.grains.position[i], s.grains.radius[i], test::kDensity);
  s.grains = kept;
  s.box = Box::around({0.0, 0.0, 0.0}, {spread * s.box.length(0), spread * s.box.length(1), spread * s.box.length(2)});
  Wall& top = s.box.walls[kZMax];
  top.control = WallControl::servo;
  top.target_stress = 5.0e3;
  s.box.servo.max_speed = 1e-4 * test::min_radius(s.grains) / s.dt;
  s.prepare();
  test::randomise_velocities(s.grains, speed, speed / 0.6e-3, 4242);
  s.refresh_forces();
  return s;
}

struct Counts {
  int relists = 0;
  std::int64_t touching = 0;
};

// Steps both `steps` times; the step reports must agree too (relists, touching pairs, overlaps).
Counts step_both(Simulation& one, Domain& domain, int steps) {
  Counts c;
  for (int k = 0; k < steps; ++k) {
    const StepReport a = one.advance(), b = domain.local().advance();
    EXPECT_EQ(a.relisted, b.relisted) << "step " << one.step;
    EXPECT_EQ(a.contacts.touching, b.contacts.touching) << "step " << one.step;
    EXPECT_TRUE(same_bits(a.contacts.max_overlap_ratio, b.contacts.max_overlap_ratio)) << "step " << one.step;
    c.relists += a.relisted;
    c.touching = a.contacts.touching;
  }
  return c;
}

TEST(Domain, RunsOnTheRanksItWasStartedOn) {
  ASSERT_GT(expected_ranks, 0) << "run with --ranks=K (tests/CMakeLists.txt)";
  EXPECT_EQ(world().size(), expected_ranks);
}

TEST(Domain, DryPackingGivesTheBitsOfOneProcess) {
  for (const int threads : {1, 2}) {
    omp_set_num_threads(threads);
    Simulation one = packing();
    Domain domain(one, world());
    expect_same_state(one, domain, "start");
    const Counts c = step_both(one, domain, 600);
    expect_same_state(one, domain, std::to_string(threads) + " threads per rank");
    EXPECT_GT(c.relists, 0);
    EXPECT_GT(c.touching, 1000);
    EXPECT_NE(one.box.walls[kZMax].inward_speed, 0.0);  // the servo wall moved
    if (world().rank() == 0)
      std::printf("%d ranks, %d threads: 600 steps, %d relists, %lld touching pairs; rank 0 holds %zu ghosts\n",
                  world().size(), threads, c.relists, static_cast<long long>(c.touching), domain.ghosts());
  }
  omp_set_num_threads(1);
}

// A domain started from a state with history (a continuation, a triaxial run's shear): the
// springs go to the ranks whose pairs hold them.
TEST(Domain, StartsFromAStateWithSprings) {
  Simulation one = packing();
  for (int k = 0; k < 300; ++k) one.advance();
  ASSERT_GT(one.contacts().records(one.grains).size(), 1000u);
  one.relist();  // as the run loop's state is when it starts its ranks: the next relists fall alike
  Domain domain(one, world());
  expect_same_state(one, domain, "started at step 300");
  step_both(one, domain, 300);
  expect_same_state(one, domain, "300 steps on");
}

// The grains as a gas at 10 m/s (the packing spread to twice its size, a solid fraction of 0.08):
// in 1500 steps each travels several radii, through the other ranks' regions, so that every relist
// hands the ghosts over anew.
TEST(Domain, GrainsTravellingThroughOtherRanksKeepTheBits) {
  Simulation one = packing(0, 10.0, 2.0);
  Domain domain(one, world());
  const std::vector<Vec3> start = one.grains.position;
  const Counts c = step_both(one, domain, 1500);
  expect_same_state(one, domain, "gas");
  double travel = 0.0;
  for (std::size_t i = 0; i < start.size(); ++i) travel += norm(one.grains.position[i] - start[i]);
  travel /= static_cast<double>(start.size());
  EXPECT_GT(travel, 4.0 * test::min_radius(one.grains));
  EXPECT_GT(c.relists, 20);
  if (world().rank() == 0)
    std::printf("%d ranks: mean travel %.2f smallest radii, %d relists, %d rebalances\n", world().size(),
                travel / test::min_radius(one.grains), c.relists, domain.rebalances());
}

// 600 grains are two reduction blocks: on three or four ranks some own none.
TEST(Domain, RanksWithoutGrainsTakePart) {
  Simulation one = packing(600);
  Domain domain(one, world());
  const auto& starts = domain.starts();
  int empty = 0;
  for (std::size_t r = 0; r + 1 < starts.size(); ++r) empty += starts[r] == starts[r + 1];
  if (world().size() >= 3) {
    EXPECT_GT(empty, 0);
  }
  step_both(one, domain, 400);
  expect_same_state(one, domain, "600 grains");
}

// A compression under the affine stretch: six servo walls hold the sample's stress (its response
// summed over the ranks' blocks), the map's work, a background damping.
TEST(Domain, AffineCompressionGivesTheBitsOfOneProcess) {
  Simulation one = packing();
  for (Wall& wall : one.box.walls) {
    wall.control = WallControl::servo;
    wall.target_stress = 6.0e3;
  }
  one.set_affine(true);
  one.damping = 200.0;
  one.refresh_forces();
  Domain domain(one, world());
  const Counts c = step_both(one, domain, 600);
  expect_same_state(one, domain, "affine");
  EXPECT_GT(c.relists, 0);
  EXPECT_NE(one.box.walls[kXMin].inward_speed, 0.0);
}

// The packing with pore water, at the time step its stiffness allows; the servo wall compresses it,
// so the parts' pressures build up.
Simulation wet_packing(const PoreWaterSpec& spec, std::size_t first = 0) {
  Simulation s = packing(first);
  s.force_terms.push_back(PoreWaterTerm::build(spec, s.grains, s.box, nullptr));
  s.dt = 0.5 * stable_step(s.grains, s.material, s.force_terms_omega2()).dt_crit;
  s.refresh_forces();
  return s;
}

// Every part's volume, pressure and water alike on every rank, and returns the largest |u_P| (Pa).
double expect_same_water(const Simulation& one, const Domain& domain, const std::string& what) {
  const pore::PoreConstraint& a = find_pore_water(one)->constraint();
  const pore::PoreConstraint& b = domain.pore_water()->constraint();
  EXPECT_EQ(a.water_parts(), b.water_parts()) << what;
  double largest = 0.0;
  int differing = 0;
  for (std::int32_t p = 0; p < a.water_parts(); ++p) {
    const bool same = same_bits(a.part_pressure(p), b.part_pressure(p)) && same_bits(a.water(p), b.water(p)) &&
                      (p == a.n_parts() || same_bits(a.part_volume(p), b.part_volume(p)));
    differing += !same;
    largest = std::max(largest, std::abs(a.part_pressure(p)));
  }
  EXPECT_EQ(differing, 0) << what << ": parts whose volume, pressure or water differ";
  EXPECT_TRUE(same_bits(a.layer_volume(), b.layer_volume())) << what << ": the boundary layer";
  EXPECT_TRUE(same_bits(a.drained_water(), b.drained_water())) << what << ": the drained water";
  EXPECT_TRUE(same_bits(a.energy(), b.energy())) << what << ": the water's energy";
  return largest;
}

// The paper's water (Kw = 10 MPa, Nc = 33) with the boundary layer, and finer parts without it.
TEST(Domain, WetPackingGivesTheBitsOfOneProcess) {
  for (const int threads : {1, 2}) {
    omp_set_num_threads(threads);
    for (const PoreWaterSpec& spec : {PoreWaterSpec{}, PoreWaterSpec{.cells_per_part = 10.0, .boundary_layer = false}}) {
      Simulation one = wet_packing(spec);
      Domain domain(one, world());
      const std::string what = std::to_string(threads) + " threads, Nc = " + std::to_string(spec.cells_per_part);
      const Counts c = step_both(one, domain, 500);
      expect_same_state(one, domain, what);
      const double u = expect_same_water(one, domain, what);
      EXPECT_GT(c.relists, 0) << what;
      EXPECT_GT(u, 100.0) << what << ": the parts' pressures built up";
      if (world().rank() == 0)
        std::printf("%d ranks, %s: largest |u_P| %.0f Pa, rank 0 holds %zu ghosts\n", world().size(), what.c_str(), u,
                    domain.ghosts());
    }
  }
  omp_set_num_threads(1);
}

// Drainage through the top wall: the water flows between the parts and out, every rank stepping the
// network of every part alike.
TEST(Domain, DrainingWaterGivesTheBitsOfOneProcess) {
  PoreWaterSpec spec{.boundary_layer = false, .hydraulic_conductivity = 1e-2, .drained_walls = 1u << kZMax};
  Simulation one = wet_packing(spec);
  Domain domain(one, world());
  step_both(one, domain, 400);
  expect_same_state(one, domain, "draining");
  expect_same_water(one, domain, "draining");
  EXPECT_NE(find_pore_water(one)->constraint().drained_water(), 0.0);
}

// 600 wet grains on three or four ranks: ranks without grains own no parts.
TEST(Domain, WetRanksWithoutGrainsTakePart) {
  Simulation one = wet_packing({}, 600);
  Domain domain(one, world());
  step_both(one, domain, 300);
  expect_same_state(one, domain, "600 wet grains");
  expect_same_water(one, domain, "600 wet grains");
}

// Every grain on the last rank: the first relist moves the cuts to even the ranks' pairs, and the
// bits stay, dry and wet (each rank's share of the water made anew from the one it held).
TEST(Domain, UnevenCutsMoveAtARelist) {
  for (const bool wet : {false, true}) {
    Simulation one = wet ? wet_packing({}) : packing();
    const std::vector<std::size_t> uneven(static_cast<std::size_t>(world().size()), 0);
    std::vector<std::size_t> starts = uneven;
    starts.push_back(one.grains.size());
    Domain domain(one, world(), starts);
    const Counts c = step_both(one, domain, 600);
    const std::string what = wet ? "wet" : "dry";
    expect_same_state(one, domain, what);
    if (wet) expect_same_water(one, domain, what);
    ASSERT_GT(c.relists, 0) << what;
    if (world().size() > 1) {
      EXPECT_GE(domain.rebalances(), 1) << what;
      EXPECT_NE(domain.starts(), starts) << what;
      EXPECT_LT(domain.starts()[world().size()] - domain.starts()[world().size() - 1], one.grains.size()) << what;
    }
  }
  EXPECT_THROW(Domain(packing(), world(), {0, 7}), std::invalid_argument);
}

// A new empty directory NAME + the number of ranks in the temporary directory, made by the first
// rank before any rank goes on to write in it (a collective).
std::filesystem::path fresh_directory(const std::string& name) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / (name + std::to_string(world().size()));
  if (world().rank() == 0) {
    std::filesystem::remove_all(dir);
    std::filesystem::create_directories(dir);
  }
  world().any(false);
  return dir;
}

std::string bytes_of(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// The ranks write a checkpoint together (MPI-IO, each an even share of every dataset's rows): the
// bytes of the file one process writes of the same state, wet with drainage (every kind of
// dataset: per grain, per spring, per cell, per part, a few rows, none), and it reads back as it.
TEST(CollectiveCheckpoint, TheRanksWriteTheBytesOfOneProcess) {
  const MpiFiles files(world());
#ifndef H5_HAVE_PARALLEL
  EXPECT_EQ(files.collective(), nullptr) << "serial HDF5: the first rank writes the checkpoints";
#else
  ASSERT_NE(files.collective(), nullptr);
  Simulation one = wet_packing({.boundary_layer = false, .hydraulic_conductivity = 1e-2, .drained_walls = 1u << kZMax});
  for (int k = 0; k < 100; ++k) one.advance();
  const SavedState saved = capture(one, "rng state");
  ASSERT_GT(saved.springs.size(), 1000u);
  const std::filesystem::path dir = fresh_directory("quicksand-test-collective-");
  if (world().rank() == 0) write_checkpoint((dir / "one.h5").string(), saved);
  write_checkpoint((dir / "ranks.h5").string(), saved, files.collective());
  if (world().rank() != 0) return;
  EXPECT_EQ(bytes_of(dir / "ranks.h5"), bytes_of(dir / "one.h5")) << world().size() << " ranks";
  const SavedState back = read_checkpoint((dir / "ranks.h5").string());
  EXPECT_TRUE(same_bits(back.grains.position, saved.grains.position));
  EXPECT_TRUE(same_bits(back.springs, saved.springs));
  ASSERT_TRUE(back.pore_water.has_value());
  EXPECT_TRUE(same_bits(back.pore_water->water, saved.pore_water->water));
  EXPECT_FALSE(std::filesystem::exists(dir / "ranks.h5.partial"));
#endif
}

// Each rank writes the rows of its own grains and springs (Domain::own_part at the offsets of
// rows_of), no rank holding the whole sample: the bytes of one process's file of the same state,
// wet with drainage (every other object whole on every rank), dry after a relist, and 600 dry
// grains (on 3 and 4 ranks some own none).
TEST(CollectiveCheckpoint, TheRanksOwnPartsMakeTheBytesOfOneProcess) {
#ifdef H5_HAVE_PARALLEL
  const MpiFiles files(world());
  const std::filesystem::path dir = fresh_directory("quicksand-test-collective-parts-");
  for (const std::string what : {"wet", "dry", "600"}) {
    Simulation one = what == "wet" ? wet_packing({.boundary_layer = false, .hydraulic_conductivity = 1e-2,
                                                  .drained_walls = 1u << kZMax})
                                   : packing(what == "600" ? 600 : 0);
    Domain domain(one, world());
    const Counts c = step_both(one, domain, 400);
    EXPECT_GT(c.relists, 0) << what;
    const SavedState part = Domain::own_part(capture(domain.local(), "rng state"), domain.owned());
    const CheckpointRows rows = rows_of(world(), part);
    EXPECT_EQ(rows.grains.total, one.grains.size()) << what;
    EXPECT_EQ(part.grains.size(), domain.owned().end - domain.owned().begin) << what;
    EXPECT_EQ(rows.grains.first, domain.starts()[world().rank()]) << what;
    write_checkpoint((dir / (what + "-ranks.h5")).string(), part, files.collective(), &rows);
    if (world().rank() != 0) continue;
    const SavedState saved = capture(one, "rng state");
    EXPECT_GT(saved.springs.size(), what == "600" ? 100u : 1000u) << what;
    EXPECT_EQ(rows.springs.total, saved.springs.size()) << what;
    write_checkpoint((dir / (what + "-one.h5")).string(), saved);
    EXPECT_EQ(bytes_of(dir / (what + "-ranks.h5")), bytes_of(dir / (what + "-one.h5"))) << what << ", "
                                                                                          << world().size() << " ranks";
  }
#endif
}

// A rank whose rows lie outside the dataset (its offset one row too far) fails at that dataset, and
// so does every rank, before HDF5's collective write: none waits in it for that rank (it hung so).
TEST(CollectiveCheckpoint, RowsOutsideTheDatasetFailEveryRankWithoutAHang) {
#ifdef H5_HAVE_PARALLEL
  const MpiFiles files(world());
  Simulation one = packing();
  Domain domain(one, world());
  for (int k = 0; k < 100; ++k) domain.local().advance();
  const SavedState part = Domain::own_part(capture(domain.local(), "rng state"), domain.owned());
  CheckpointRows rows = rows_of(world(), part);
  const bool last = world().rank() == world().size() - 1;
  // Asked of every rank: one rank leaving the test alone would leave the others in a collective.
  ASSERT_FALSE(world().any(last && part.springs.empty())) << "the last rank's grains have contacts";
  if (last) ++rows.springs.first;
  const std::filesystem::path dir = fresh_directory("quicksand-test-collective-outside-");
  const std::string path = (dir / "checkpoint.h5").string();
  try {
    write_checkpoint(path, part, files.collective(), &rows);
    ADD_FAILURE() << "rank " << world().rank() << ": no error";
  } catch (const CheckpointError& e) {
    EXPECT_NE(std::string(e.what()).find("cannot write 'contacts/id_i'"), std::string::npos) << e.what();
  }
  if (world().rank() != 0) return;
  EXPECT_FALSE(std::filesystem::exists(path));
  EXPECT_FALSE(std::filesystem::exists(path + ".partial"));
#endif
}

// One rank's object that fails is every rank's: all throw at it (none waits in a collective call
// for the others), the half-written file goes, and the checkpoint it would have replaced stays.
TEST(CollectiveCheckpoint, AFailureOnOneRankIsEveryRanks) {
#ifdef H5_HAVE_PARALLEL
  const MpiFiles files(world());
  Simulation one = packing(600);
  const SavedState saved = capture(one, "rng state");
  const std::filesystem::path dir = fresh_directory("quicksand-test-collective-failure-");
  const std::string path = (dir / "checkpoint.h5").string();
  write_checkpoint(path, saved, files.collective());
  const std::string before = world().rank() == 0 ? bytes_of(path) : "";
  const bool last = world().rank() == world().size() - 1;
  try {
    hdf5::write_sealed<CheckpointError>(path, [&](hdf5::Writer<CheckpointError>& w) {
      w.doubles("walls", {1.0, 2.0, 3.0});
      w.done(!last, "grains/id");  // the last rank's write of it failed
      ADD_FAILURE() << "rank " << world().rank() << " went on past the failed object";
    }, files.collective());
    ADD_FAILURE() << "rank " << world().rank() << ": no error";
  } catch (const CheckpointError& e) {
    EXPECT_NE(std::string(e.what()).find("cannot write 'grains/id'"), std::string::npos) << e.what();
  }
  if (world().rank() != 0) return;
  EXPECT_EQ(bytes_of(path), before);
  EXPECT_FALSE(std::filesystem::exists(path + ".partial"));
#endif
}

}  // namespace
}  // namespace quicksand

int main(int argc, char** argv) {
  quicksand::MpiSession mpi(&argc, &argv);
  testing::InitGoogleTest(&argc, argv);
  for (int k = 1; k < argc; ++k)
    if (std::strncmp(argv[k], "--ranks=", 8) == 0) quicksand::expected_ranks = std::atoi(argv[k] + 8);
  return RUN_ALL_TESTS();
}
