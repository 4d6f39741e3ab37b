// The message of the SceneError that parsing and setting up a scene text throws (empty when none):
// what the scene tests compare with the expected file, line, key and value.
#pragma once

#include <string>

#include "engine/core/random.hpp"
#include "engine/scene/scene.hpp"
#include "engine/scene/scene_setup.hpp"

namespace quicksand::test {

inline std::string scene_error(const std::string& text) {
  try {
    const Scene s = parse_scene(text, "bad.toml");
    Simulation sim;
    Rng rng(s.seed);
    build_state(s, rng, sim);
    apply_settings(s, sim);
    apply_time_step(s, sim);
  } catch (const SceneError& e) {
    return e.what();
  }
  return "";
}

}  // namespace quicksand::test
