# Benchmarks: never run as tests (tests never fail because a machine is slow).
add_executable(quicksand_bench_run quicksand_bench_run.cpp)
target_link_libraries(quicksand_bench_run PRIVATE quicksand_engine CLI11::CLI11 nlohmann_json::nlohmann_json quicksand_warnings)
if(QUICKSAND_USES_MPI)
  # `mpiexec -n K quicksand_bench_run`: the packing on K ranks (bench/compare_peers.py --ranks).
  target_link_libraries(quicksand_bench_run PRIVATE quicksand_mpi)
  target_compile_definitions(quicksand_bench_run PRIVATE QUICKSAND_HAS_MPI)
endif()

find_package(benchmark REQUIRED)
add_executable(quicksand_micro_benchmarks micro_benchmarks.cpp)
target_link_libraries(quicksand_micro_benchmarks PRIVATE quicksand_engine benchmark::benchmark quicksand_warnings)
target_compile_definitions(quicksand_micro_benchmarks PRIVATE QUICKSAND_TEST_DATA="${PROJECT_SOURCE_DIR}/tests/data")

# The pore mesh's build time (Delaunay + METIS) and its per-step forces on a packing file.
add_executable(quicksand_pore_build_timing pore_build_timing.cpp)
target_link_libraries(quicksand_pore_build_timing PRIVATE quicksand_engine quicksand_warnings)
# Where the stiffest pore mode lives (the wet dt): bound, power iteration, the stiffest parts.
add_executable(quicksand_pore_stiffness_profile pore_stiffness_profile.cpp)
target_link_libraries(quicksand_pore_stiffness_profile PRIVATE quicksand_engine quicksand_warnings)
# The flow network alone (a rigid skeleton) against Terzaghi and a permeameter: its own error.
add_executable(quicksand_network_consolidation network_consolidation.cpp)
target_link_libraries(quicksand_network_consolidation PRIVATE quicksand_test_support CLI11::CLI11 quicksand_warnings)
# The DEM column's own consolidation against Terzaghi (the drainage test's procedure), on any packing.
add_executable(quicksand_dem_consolidation dem_consolidation.cpp)
target_link_libraries(quicksand_dem_consolidation PRIVATE quicksand_test_support CLI11::CLI11 quicksand_warnings)

# Studies: the engine's run loop on a scene family (a CSV for the docs' charts).
add_executable(quicksand_stability_sweep stability_sweep.cpp)
target_link_libraries(quicksand_stability_sweep PRIVATE quicksand_test_support CLI11::CLI11 nlohmann_json::nlohmann_json quicksand_warnings)
add_executable(quicksand_feature_cost feature_cost.cpp)
target_link_libraries(quicksand_feature_cost PRIVATE quicksand_engine CLI11::CLI11 quicksand_warnings)
target_compile_definitions(quicksand_feature_cost PRIVATE QUICKSAND_TEST_DATA="${PROJECT_SOURCE_DIR}/tests/data")
add_executable(quicksand_inverted_cells inverted_cells.cpp)
target_link_libraries(quicksand_inverted_cells PRIVATE quicksand_engine CLI11::CLI11 quicksand_warnings)

if(QUICKSAND_USES_VTK)
  # Writing one snapshot and rendering one frame of the 14000-grain packing with pore water.
  add_executable(quicksand_snapshot_bench snapshot_bench.cpp)
  target_link_libraries(quicksand_snapshot_bench PRIVATE quicksand_export quicksand_render CLI11::CLI11
    nlohmann_json::nlohmann_json quicksand_warnings)
endif()

if(QUICKSAND_BUILDS_VIEWER)
  # The viewer's first frame, snapshot change and region move on the 14000-grain run (docs/viewer.md).
  add_executable(quicksand_viewer_bench viewer_bench.cpp)
  target_link_libraries(quicksand_viewer_bench PRIVATE quicksand_gui CLI11::CLI11 nlohmann_json::nlohmann_json
    quicksand_warnings)
endif()
