# The engine: grains, contacts, walls, integrator, measurements, scenes, checkpoints.
# It knows no VTK and no Qt (docs/architecture.md).
# One library in five folders, each depending only on those before it (tests/structure/layers_test.py):
# core (the physics of a step and its measures), parallel (a rank's share of a distributed run, on
# core's Comm interface), scene (scene files and the initial state), io (checkpoints, series,
# run.json), protocol (the run loop and the triaxial protocol).
add_library(quicksand_engine STATIC
  core/neighbour_list.cpp
  core/kernel_level.cpp
  core/contacts.cpp
  core/walls.cpp
  core/stability.cpp
  core/simulation.cpp
  core/sample_response.cpp
  core/team_choice.cpp
  core/measure.cpp
  core/contact_records.cpp
  core/saved_state.cpp
  core/pore_water_term.cpp
  parallel/domain.cpp
  scene/packing_file.cpp
  scene/scene.cpp
  scene/generator.cpp
  scene/resources.cpp
  scene/scene_setup.cpp
  io/hdf5_digest.cpp
  io/checkpoint.cpp
  io/series.cpp
  io/run_record.cpp
  io/memory_reserve.cpp
  protocol/equilibrium.cpp
  protocol/run.cpp
  protocol/run_files.cpp
  protocol/runner.cpp
  protocol/triaxial.cpp
  protocol/cyclic.cpp
)
target_include_directories(quicksand_engine PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(quicksand_engine
  PUBLIC Eigen3::Eigen OpenMP::OpenMP_CXX
  PRIVATE tomlplusplus::tomlplusplus quicksand_hdf5 nlohmann_json::nlohmann_json
  PRIVATE quicksand_warnings quicksand_cpu)

# The pore-water constraint is a library of its own (it includes only engine/core/vec3.hpp, so the
# dependency runs one way: engine -> pore); core/pore_water_term.cpp wires it in as a force term.
add_subdirectory(pore)
target_link_libraries(quicksand_engine PUBLIC quicksand_pore)
target_compile_definitions(quicksand_engine PRIVATE QUICKSAND_VERSION="${PROJECT_VERSION}")
# The contact batch loop (contact_batch.hpp) vectorises only if sqrt sets no errno and the
# compiler may evaluate both sides of a select (no floating-point traps are used). Values are
# unchanged: IEEE results, no reassociation, no fast-math.
target_compile_options(quicksand_engine PUBLIC -fno-math-errno -fno-trapping-math)

# The engine's Comm on MPI (engine/mpi), for the apps and tests that start a distributed run, and
# the ranks' collective checkpoint files; built where MPI is found. Nothing else in the engine
# knows MPI.
if(QUICKSAND_USES_MPI)
  add_library(quicksand_mpi STATIC mpi/mpi_comm.cpp mpi/mpi_files.cpp)
  target_link_libraries(quicksand_mpi PUBLIC quicksand_engine MPI::MPI_C PRIVATE quicksand_hdf5 quicksand_warnings)
  # The C interface from C++: without these mpi.h brings the deprecated C++ bindings' symbols.
  target_compile_definitions(quicksand_mpi PRIVATE OMPI_SKIP_MPICXX MPICH_SKIP_MPICXX)
endif()
