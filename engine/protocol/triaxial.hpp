// The triaxial protocol of docs/physics.md section 5 as two stages of one run directory:
//   DIR/compression/  isotropic compression with mu0 until at rest (a run directory of its own)
//   DIR/              undrained shearing from the compressed sample (series, checkpoint, run.json)
// A shear can also start from another run's compressed sample (`from`): compress once, shear many
// times (the Kw and Nc studies share one sample).
#pragma once

#include <filesystem>
#include <optional>
#include <ostream>

#include "engine/protocol/runner.hpp"
#include "engine/scene/scene.hpp"

namespace quicksand {

struct StageScenes {
  Scene compression, shear;
};
// The two plain scenes a triaxial scene stands for (scene.triaxial must be set).
StageScenes stage_scenes(const Scene& scene);

// The compressed sample of a run directory: DIR/compression/checkpoint.h5 of a triaxial run, or
// DIR/checkpoint.h5 of a plain compression run, whose run.json says it came to rest. SceneError
// (naming the key) when the scene's grains, seed or compression differ from the sample's.
std::filesystem::path compressed_sample(const Scene& scene, const std::filesystem::path& run_dir);

// Runs both stages (or the shear alone from `from`); `options.restart` continues the run's own
// compression or shear checkpoint. Returns the last stage's result; not_at_rest when the
// compression did not come to rest within its steps (nothing is sheared then).
RunResult run_triaxial(const Scene& scene, const RunOptions& options,
                       const std::optional<std::filesystem::path>& from, std::ostream& log);

}  // namespace quicksand
