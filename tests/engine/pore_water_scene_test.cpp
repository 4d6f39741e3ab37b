// The [pore_water] table of a scene (docs/physics.md section 3): the paper's defaults, no pore
// water without it, and bad values refused naming the key, its line and what was expected.
#include <gtest/gtest.h>

#include <initializer_list>
#include <string>

#include "engine/scene/scene.hpp"
#include "engine_test_support.hpp"

namespace quicksand {
namespace {


const std::string& kTwoGrains = test::kTwoListedGrains;

std::string error_of(const std::string& text) {
  try {
    parse_scene(text, "bad.toml");
  } catch (const SceneError& e) {
    return e.what();
  }
  return "";
}

void expect_error(const std::string& table, std::initializer_list<std::string> parts) {
  const std::string msg = error_of(kTwoGrains + table);
  ASSERT_FALSE(msg.empty()) << "no error for:\n" << table;
  for (const auto& p : parts)
    EXPECT_NE(msg.find(p), std::string::npos) << "'" << p << "' not in: " << msg;
}

// (d) [pore_water] parses with the paper's defaults; absent, there is no pore water; bad values
// name the key, its line and what was expected.
TEST(PoreWater, SceneKeys) {
  EXPECT_FALSE(parse_scene(kTwoGrains, "dry.toml").pore_water);
  const Scene defaults = parse_scene(kTwoGrains + "[pore_water]\n", "wet.toml");
  ASSERT_TRUE(defaults.pore_water);
  EXPECT_EQ(defaults.pore_water->kw, 10e6);
  EXPECT_EQ(defaults.pore_water->cells_per_part, 33.0);
  EXPECT_EQ(defaults.pore_water->seed, 1);
  EXPECT_TRUE(defaults.pore_water->boundary_layer);
  EXPECT_FALSE(defaults.pore_water->wall_cells_in_layer);
  EXPECT_TRUE(parse_scene(kTwoGrains + "[pore_water]\nwall_cells = \"layer\"\n", "wet.toml")
                  .pore_water->wall_cells_in_layer);
  const Scene set = parse_scene(kTwoGrains +
                                    "[pore_water]\nkw = 2e7\ncells_per_part = 3\nseed = 5\nbuild = "
                                    "\"start\"\nboundary_layer = false\n",
                                "wet.toml");
  ASSERT_TRUE(set.pore_water);
  EXPECT_EQ(set.pore_water->kw, 2e7);
  EXPECT_EQ(set.pore_water->cells_per_part, 3.0);
  EXPECT_EQ(set.pore_water->seed, 5);
  EXPECT_FALSE(set.pore_water->boundary_layer);

  expect_error("[pore_water]\nkw = -1\n", {"bad.toml:8:", "key 'pore_water.kw'", ">= 0", "-1"});
  expect_error("[pore_water]\nkw = \"stiff\"\n", {"key 'pore_water.kw'", "bulk modulus"});
  expect_error("[pore_water]\ncells_per_part = 0.5\n",
               {"bad.toml:8:", "key 'pore_water.cells_per_part'", ">= 1"});
  expect_error("[pore_water]\nseed = -1\n", {"key 'pore_water.seed'", "METIS seed"});
  expect_error("[pore_water]\nseed = 1.5\n", {"key 'pore_water.seed'"});
  expect_error("[pore_water]\nseed = 3000000000\n", {"key 'pore_water.seed'", "2147483647"});
  expect_error("[pore_water]\nbuild = \"always\"\n", {"key 'pore_water.build'", "'start'"});
  expect_error("[pore_water]\nboundary_layer = 1\n",
               {"bad.toml:8:", "key 'pore_water.boundary_layer'", "true or false"});
  expect_error("[pore_water]\nwall_cells = \"walls\"\n", {"key 'pore_water.wall_cells'", "'parts'", "'layer'"});
  expect_error("[pore_water]\nboundary_layer = false\nwall_cells = \"layer\"\n",
               {"key 'pore_water.wall_cells'", "'parts' with boundary_layer = false"});
  EXPECT_FALSE(defaults.pore_water->remesh_inverted);  // the mesh is kept
  EXPECT_EQ(parse_scene(kTwoGrains + "[pore_water]\nremesh_inverted = 0.001\n", "wet.toml").pore_water->remesh_inverted,
            0.001);
  for (const char* bad : {"-0.1", "1.5", "\"often\"", "nan"})
    expect_error(std::string("[pore_water]\nremesh_inverted = ") + bad + "\n",
                 {"bad.toml:8:", "key 'pore_water.remesh_inverted'", "a fraction of the cells in [0, 1]"});
  expect_error("[pore_water]\nkww = 1e7\n", {"bad.toml:8:", "unknown key 'pore_water.kww'", "kw"});
  const std::string not_a_table = error_of("pore_water = 1e7\n" + kTwoGrains);
  EXPECT_NE(not_a_table.find("bad.toml:1:"), std::string::npos) << not_a_table;
  EXPECT_NE(not_a_table.find("key 'pore_water': expected a table"), std::string::npos)
      << not_a_table;
}

}  // namespace
}  // namespace quicksand
