// Writes the VTK snapshots of a run directory (docs/run_directory.md): each snapshot is
// snapshots/step_NNNNNNNNNN.vtm, a multiblock of the grains, contacts, pores (not in a dry run) and
// walls files in snapshots/step_NNNNNNNNNN/ (a distributed run's grains, contacts and pores in one
// piece per rank, with their .pvtp / .pvtu), and run.pvd at the top lists every snapshot with its
// time. Inline binary, zlib. Every file is made in memory, written under a temporary name and
// renamed, the .vtm after its pieces and run.pvd last, so a reader never sees half a snapshot.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "engine/io/series.hpp"
#include "engine/core/simulation.hpp"
#include "engine/protocol/runner.hpp"

namespace quicksand::vtk_export {

class SnapshotWriter {
 public:
  // `append`: a run continued in its own directory adds to its run.pvd (entries at or after a new
  // snapshot's time are replaced: they belong to a continuation that is being redone). Otherwise
  // the first snapshot starts a new run.pvd and removes the snapshots/ of a run it overwrites.
  SnapshotWriter(std::filesystem::path run_dir, bool append);
  // Writes one snapshot of the state and updates run.pvd; throws std::runtime_error naming the
  // file it could not write (or the run.pvd it could not read). With ranks (`piece`), a
  // collective: each rank writes its piece of the grains, contacts and pores, the first the
  // summaries (.pvtp, .pvtu), the walls, the .vtm and run.pvd; all fail if one does.
  void write(const Simulation& s, const SnapshotPiece& piece = {});
  // A continued run (StageOutputs::resume): drops the snapshots after `time`, and the one at it
  // unless `keep_at_time`, from run.pvd and snapshots/; whether one of `time` is left.
  bool resume(double time, bool keep_at_time);

  std::size_t snapshots() const { return entries_.size(); }

 private:
  struct Entry {
    double time;
    std::string file;  // relative to the run directory
  };
  struct BlockFiles {
    std::string name;
    std::vector<std::string> files;  // relative to the snapshot's directory: one, or a piece a rank
  };
  void start();
  std::vector<BlockFiles> write_pieces(const Simulation& s, const SnapshotPiece& piece,
                                       const std::filesystem::path& pieces) const;
  void write_collection() const;

  std::filesystem::path dir_;
  bool append_;
  bool started_ = false;
  std::vector<Entry> entries_;
};

}  // namespace quicksand::vtk_export
