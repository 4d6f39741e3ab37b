# The engine: grains, contacts, walls, integrator, measurements, scenes, checkpoints.
# It knows no VTK and no Qt (docs/architecture.md).
add_library(quicksand_engine STATIC
  neighbour_list.cpp
  contacts.cpp
  walls.cpp
  stability.cpp
  simulation.cpp
  measure.cpp
  packing_file.cpp
  scene.cpp
  snapshot.cpp
  generator.cpp
  scene_setup.cpp
  checkpoint.cpp
  series.cpp
  runner.cpp
)
target_include_directories(quicksand_engine PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(quicksand_engine
  PUBLIC Eigen3::Eigen OpenMP::OpenMP_CXX
  PRIVATE tomlplusplus::tomlplusplus HDF5::HDF5 nlohmann_json::nlohmann_json
  PRIVATE quicksand_warnings)

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/pore/CMakeLists.txt)
  add_subdirectory(pore)
endif()
target_compile_definitions(quicksand_engine PRIVATE QUICKSAND_VERSION="${PROJECT_VERSION}")
# The contact batch loop (contact_batch.hpp) vectorises only if sqrt sets no errno and the
# compiler may evaluate both sides of a select (no floating-point traps are used). Values are
# unchanged: IEEE results, no reassociation, no fast-math.
target_compile_options(quicksand_engine PUBLIC -fno-math-errno -fno-trapping-math)
