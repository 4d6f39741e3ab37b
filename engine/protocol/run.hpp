// The run of a scene into its run directory, as `quicksand run` and the Python module start it.
#pragma once

#include <filesystem>
#include <optional>
#include <ostream>

#include "engine/protocol/runner.hpp"
#include "engine/scene/scene.hpp"

namespace quicksand {

// One writer per run directory: an advisory lock (flock) on DIR/run.lock, held while the object
// lives and released by the kernel when the process ends, however it ends, so a killed run leaves
// no stale lock. The file keeps the holder's pid for the refusal's message. Readers (the viewer,
// ParaView) do not take it. Throws RunDirectoryError where another process holds it or the
// directory cannot be made.
class RunDirectoryLock {
 public:
  explicit RunDirectoryLock(const std::filesystem::path& dir);
  ~RunDirectoryLock();
  RunDirectoryLock(const RunDirectoryLock&) = delete;
  RunDirectoryLock& operator=(const RunDirectoryLock&) = delete;

 private:
  std::filesystem::path dir_;
  bool made_dir_ = false, made_lock_ = false;  // by this run
  int fd_ = -1;
};

// A triaxial scene by its two stages (run_triaxial; `from`: shear that run's compressed sample),
// any other by run_scene, with options.out_dir locked for the whole run (by the first rank of a
// distributed one): a second writer (another shell, a --restart or --overwrite of a run still
// going, two copies started at once) is refused before it touches a file. `from` with a scene that is not triaxial: std::invalid_argument
// (the callers refuse it first, naming their own option).
RunResult run(const Scene& scene, const RunOptions& options,
              const std::optional<std::filesystem::path>& from, std::ostream& log);

}  // namespace quicksand
