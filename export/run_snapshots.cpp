#include "export/run_snapshots.hpp"

namespace quicksand::vtk_export {

namespace {

bool continues(const std::optional<std::filesystem::path>& restart, const std::filesystem::path& dir) {
  return restart && continues_run(*restart, dir);
}

void hook(StageOutputs& outputs, SnapshotWriter& writer) {
  outputs.snapshot = [&writer](const Simulation& s, const SnapshotPiece& piece) { writer.write(s, piece); };
  outputs.resume = [&writer](double time, bool keep) { return writer.resume(time, keep); };
}

}  // namespace

RunSnapshots::RunSnapshots(const std::filesystem::path& out_dir,
                           const std::optional<std::filesystem::path>& restart)
    : run_(out_dir, continues(restart, out_dir)),
      compression_(out_dir / "compression", continues(restart, out_dir / "compression")) {}

void RunSnapshots::attach(RunOptions& options) {
  hook(options.outputs, run_);
  hook(options.compression_outputs, compression_);
}

}  // namespace quicksand::vtk_export
