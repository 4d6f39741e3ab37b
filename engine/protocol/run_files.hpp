// The files of a run directory as the step loop writes them: the series rows, the snapshots (the
// caller's hook), the checkpoints with series.h5, and grains.csv. A write that fails (a full
// disk, an unwritable folder) is recorded instead of thrown: the run stops after the step with
// what can still be written, a checkpoint that fails leaves the previous one valid, and the
// outcome names the file (RunOutcome::output_failed, exit 5). It keeps room in the address space
// for its writes (MemoryReserve), given to them while they run.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>

#include "engine/io/checkpoint.hpp"
#include "engine/io/memory_reserve.hpp"
#include "engine/protocol/runner.hpp"
#include "engine/io/series.hpp"
#include "engine/core/saved_state.hpp"

namespace quicksand {

class RunFiles {
 public:
  // `resume`: a continuation of the directory's own checkpoint, whose outputs are first cut back
  // to it (SeriesWriter, StageOutputs::resume). Without `writes` (the ranks of a distributed run
  // but the first) nothing is written or touched but, with `collective`, the checkpoints, which
  // every rank writes together (hdf5::Collective). `room`: the bytes of address space kept for
  // the writes (std::runtime_error, saying so, when the address space has not that much room).
  RunFiles(const std::filesystem::path& dir, const StageOutputs& hooks, std::optional<SeriesResume> resume,
           std::size_t room, bool writes = true, const hdf5::Collective* collective = nullptr);

  // Around a step's outputs (and whatever gathers their state): the room is theirs between the two;
  // take_room_back is false when it is no longer there (memory is short: the next outputs might
  // fail inside HDF5 or VTK). After release_room alone (the run's last outputs) it stays theirs.
  void release_room() { room_.release(); }
  bool take_room_back();
  std::size_t room_bytes() const { return room_.bytes(); }
  // "the N MB of address space the run keeps for writing its files"
  std::string room_text() const;

  // At a continuation's start: the snapshot of the checkpoint's time, when due and not kept (its
  // write failed when the run stopped there), is written again.
  // With ranks (`piece`) every rank calls it and learns the first rank's answer.
  void resume_snapshots(const Simulation& s, double time, bool due, const SnapshotPiece& piece);

  // A series row: measure_row of the state, which on ranks every rank measures (a collective over
  // their shares) and the first writes.
  void row(const SeriesRow& row);
  // At most once per step; with ranks on every rank, each writing its piece.
  void snapshot(const Simulation& s, const SnapshotPiece& piece);
  void checkpoint(const SavedState& saved);  // checkpoint.h5, then series.h5 from the rows so far
  // Where the ranks write the checkpoint together: each from its own part of the state
  // (Domain::own_part), which no rank then gathers whole (a collective).
  bool writes_checkpoint_parts() const { return collective_ != nullptr; }
  void checkpoint_part(const SavedState& part);
  void grains(const Grains& g);           // grains.csv

  bool failed() const { return !failure_.empty(); }
  const std::string& failure() const { return failure_; }  // the first write that failed
  std::filesystem::path checkpoint_path() const { return dir_ / "checkpoint.h5"; }
  // The step of the checkpoint.h5 this run wrote last (a continuation's: the one it started from).
  std::optional<std::int64_t> checkpoint_step() const { return checkpoint_step_; }

 private:
  template <class Write>
  bool guarded(const std::string& what, Write write);
  void write_checkpoint_file(const SavedState& saved, const CheckpointRows* rows);

  std::filesystem::path dir_;
  const StageOutputs& hooks_;
  bool writes_;
  const hdf5::Collective* collective_;
  MemoryReserve room_;
  std::optional<SeriesWriter> series_;
  std::int64_t snapped_ = -1;
  std::optional<std::int64_t> checkpoint_step_;
  std::string failure_;
  // A failed row keeps the checkpoint where it was (a continuation would lack that row); a failed
  // snapshot hook is not called again. Either way the run stops after the step.
  bool series_failed_ = false, snapshot_failed_ = false;
};

void write_grains_csv(const std::filesystem::path& path, const Grains& g);

}  // namespace quicksand
