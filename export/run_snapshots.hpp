// The VTK snapshots of a whole run (`quicksand run`, the Python module's run): the run's own in
// DIR and, for a triaxial run, its compression stage's in DIR/compression, each appended to when
// the run continues that directory's checkpoint.
#pragma once

#include <filesystem>
#include <optional>

#include "engine/protocol/runner.hpp"
#include "export/snapshot_writer.hpp"

namespace quicksand::vtk_export {

class RunSnapshots {
 public:
  RunSnapshots(const std::filesystem::path& out_dir, const std::optional<std::filesystem::path>& restart);
  // Sets the snapshot hooks of `options`' two stages to these writers (which must outlive the run).
  void attach(RunOptions& options);
  std::size_t run_snapshots() const { return run_.snapshots(); }
  std::size_t compression_snapshots() const { return compression_.snapshots(); }

 private:
  SnapshotWriter run_, compression_;
};

}  // namespace quicksand::vtk_export
