# The engine: grains, contacts, walls, integrator, measurements, scenes, checkpoints.
# It knows no VTK and no Qt (docs/architecture.md).
add_library(quicksand_engine STATIC
  neighbour_list.cpp
  contacts.cpp
  walls.cpp
  stability.cpp
  simulation.cpp
  measure.cpp
  contact_records.cpp
  packing_file.cpp
  scene.cpp
  saved_state.cpp
  generator.cpp
  resources.cpp
  scene_setup.cpp
  hdf5_digest.cpp
  checkpoint.cpp
  series.cpp
  triaxial.cpp
  run_files.cpp
  equilibrium.cpp
  run_record.cpp
  runner.cpp
  pore_water_term.cpp
)
target_include_directories(quicksand_engine PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(quicksand_engine
  PUBLIC Eigen3::Eigen OpenMP::OpenMP_CXX
  PRIVATE tomlplusplus::tomlplusplus quicksand_hdf5 nlohmann_json::nlohmann_json
  PRIVATE quicksand_warnings)

# The pore-water constraint is a library of its own (it includes only engine/vec3.hpp, so the
# dependency runs one way: engine -> pore); pore_water_term.cpp wires it in as a force term.
add_subdirectory(pore)
target_link_libraries(quicksand_engine PUBLIC quicksand_pore)
target_compile_definitions(quicksand_engine PRIVATE QUICKSAND_VERSION="${PROJECT_VERSION}")
# The contact batch loop (contact_batch.hpp) vectorises only if sqrt sets no errno and the
# compiler may evaluate both sides of a select (no floating-point traps are used). Values are
# unchanged: IEEE results, no reassociation, no fast-math.
target_compile_options(quicksand_engine PUBLIC -fno-math-errno -fno-trapping-math)
