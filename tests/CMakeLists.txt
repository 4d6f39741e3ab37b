find_package(GTest REQUIRED)
include(GoogleTest)

# One executable per test file; the data folder (packings, scenes) is passed as a definition.
function(quicksand_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE quicksand_engine GTest::gtest_main quicksand_warnings)
  target_compile_definitions(${name} PRIVATE QUICKSAND_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 120)
endfunction()

# Engine physics (PHYSICS.md sections 1-2).
quicksand_test(test_collision engine/collision_test.cpp)
quicksand_test(test_conservation engine/conservation_test.cpp)
quicksand_test(test_friction engine/friction_test.cpp)
quicksand_test(test_rolling engine/rolling_test.cpp)
quicksand_test(test_servo_stress engine/servo_stress_test.cpp)
quicksand_test(test_threads engine/threads_test.cpp)
quicksand_test(test_stability engine/stability_test.cpp)

add_subdirectory(pore)

# Scenes, run loop, checkpoints.
quicksand_test(test_scene engine/scene_test.cpp)
quicksand_test(test_run engine/run_test.cpp)

# The pore-water stage in the engine (PHYSICS.md section 3): energy, squeeze, dt, scenes, restarts.
quicksand_test(test_pore_water engine/pore_water_test.cpp)
target_link_libraries(test_pore_water PRIVATE nlohmann_json::nlohmann_json)  # reads run.json
