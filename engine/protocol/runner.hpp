// Runs a scene to its end: the step loop with its stop condition, the blow-up guard (docs/physics.md
// section 2), the time series and the files of the run directory that the engine owns.
#pragma once

#include <atomic>
#include <filesystem>
#include <functional>
#include <iosfwd>
#include <optional>
#include <stdexcept>
#include <string>

#include "engine/scene/scene.hpp"
#include "engine/io/series.hpp"
#include "engine/core/comm.hpp"
#include "engine/core/simulation.hpp"

namespace quicksand {

namespace hdf5 {
struct Collective;
}

// What of a snapshot a process writes: in a distributed run every rank its own run `grains` of the
// whole sample's global order (one piece per rank: the writers agree through `ranks`, a
// collective), in one process everything.
struct SnapshotPiece {
  const Comm* ranks = nullptr;
  GrainRange grains{0, static_cast<std::size_t>(-1)};
};

// Receives a state to write out (apps write the run's VTK snapshots; the whole sample on every
// rank); its box holds the reference lengths the run's strains are relative to.
using SnapshotHook = std::function<void(const Simulation& state, const SnapshotPiece& piece)>;

// Called with a stage's state every StageOutputs::callback_interval steps: a caller's own servo,
// stop or live plot (the Python module). It may change the state; false stops the stage.
using StepCallback = std::function<bool(Simulation& state)>;

// What a caller writes of a stage beside the engine's own files (apps: its VTK snapshots), and
// what it does with the stage as it runs.
struct StageOutputs {
  // Called at the start of a fresh run and every `[output] snapshot_interval` steps (when > 0),
  // and at the end: with the final state, the state it stopped at on interrupt, or the last good
  // state after a blow-up. Never twice for one step. Empty: no snapshots. On every rank.
  SnapshotHook snapshot;
  // Called once, before the first step, when a run continues its own directory's checkpoint:
  // with the checkpoint's time and whether the snapshot of that time is one the uninterrupted run
  // writes too (false: the interrupted run's last, off the interval). The caller drops what it
  // wrote after that time (a run killed after its last checkpoint), and at it unless kept, and
  // says whether it holds a snapshot of that time (the run writes it again if not). On the first
  // rank only.
  std::function<bool(double time, bool keep_at_time)> resume;
  // Called after the step's outputs at every multiple of the interval counted from the stage's
  // start (so a continuation calls it at the same steps); false stops the stage after that step
  // as an interrupt does (outcome `stopped`, resumable from its checkpoint). Empty: never.
  StepCallback callback;
  std::int64_t callback_interval = 0;
};

struct RunOptions {
  std::filesystem::path out_dir;
  std::optional<std::filesystem::path> restart;  // a checkpoint.h5 to continue from
  bool progress = false;  // a progress line on the log (for a terminal)
  // A directory that holds a run already (its run.json) is refused unless this is set, or the run
  // continues that directory's own checkpoint: a new run must not overwrite results.
  bool overwrite = false;
  // Set (from a signal handler) to stop after the current step, writing a checkpoint to resume from.
  const std::atomic<bool>* stop = nullptr;
  StageOutputs outputs;
  StageOutputs compression_outputs;  // a triaxial run's compression stage (its own DIR/compression)
  // The ranks of a distributed run (apps: MPI's, under mpirun): each steps its share of the sample
  // (engine/parallel/domain.hpp) and the first writes the files (each its snapshot pieces); null or one rank: one process.
  const Comm* ranks = nullptr;
  // With ranks, where HDF5 is the parallel build (engine/mpi/mpi_files.hpp): the ranks write each
  // checkpoint together by MPI-IO; null: the first rank writes it.
  const hdf5::Collective* collective_files = nullptr;
};

// output_failed: a file of the run could not be written (a full disk, an unwritable folder): the
// run stops after that step with what can still be written (run_files.hpp), resumable from its
// last checkpoint.
// liquefied / cycles: a cyclic stage's two ends (CycleWatch).
// stopped: the caller's StageOutputs::callback asked to stop.
// error: an exception inside a step (out of memory, a library's failure): as blew_up, the last
// good state is written (on MPI ranks a RankFailure is thrown instead); or the room kept for the
// outputs was not free again after a step's outputs: the run stops there as an interrupt does.
enum class RunOutcome { completed, equilibrium, axial_strain, liquefied, cycles, not_at_rest, blew_up, interrupted, stopped, output_failed, error };

std::string to_string(RunOutcome o);

struct RunResult {
  RunOutcome outcome = RunOutcome::completed;
  std::string message;  // why it stopped, for the user
  std::int64_t steps = 0;  // of the stage, counted from its start (a continuation's included)
  double seconds = 0.0;
};

class RunDirectoryError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A distributed run that cannot start: what the scene asks that its ranks do not do yet, or what
// failed on one of them (with that rank's message).
class DistributedRunError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// An error that one rank of a distributed run met alone inside a stage's steps (out of memory, a
// library's failure): the other ranks wait for it in the step's collectives, so the job must end
// (the caller aborts it); the message names the rank, the step and the checkpoint to resume from.
class RankFailure : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Runs `set_up` on every rank of `ranks` (null: just runs it) and lets each go on only if it
// succeeded on all: the rank that failed rethrows its exception, the others a DistributedRunError
// with its message, so no rank waits in a collective for one that stopped.
void on_every_rank(const Comm* ranks, const std::function<void()>& set_up);

// Whether `checkpoint` lies in `run_dir` (both existing): a restart from there continues that run
// (same stage: its reference box, its series and run.pvd appended to) rather than starting one.
bool continues_run(const std::filesystem::path& checkpoint, const std::filesystem::path& run_dir);

// Throws SceneError / CheckpointError / RunDirectoryError on bad input before anything is
// computed; a run that blows up, or meets an error inside a step, returns blew_up or error with
// the last good state written to out_dir/checkpoint.h5.
RunResult run_scene(const Scene& scene, const RunOptions& options, std::ostream& log);

}  // namespace quicksand
