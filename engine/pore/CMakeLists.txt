# The pore-water constraint (PHYSICS.md section 3): Delaunay cells (CGAL), parts (METIS), forces.
find_package(CGAL REQUIRED)
# Debian's METIS ships neither a CMake config nor a pkg-config file.
find_path(METIS_INCLUDE_DIR metis.h REQUIRED)
find_library(METIS_LIBRARY metis REQUIRED)

cmake_path(ABSOLUTE_PATH CMAKE_CURRENT_SOURCE_DIR OUTPUT_VARIABLE _pore_dir)
cmake_path(GET _pore_dir PARENT_PATH _engine_dir)
cmake_path(GET _engine_dir PARENT_PATH QUICKSAND_PORE_REPO_ROOT)

# CGAL's Delaunay in its own object library: it is the one slow translation unit, and CGAL's
# -frounding-math should not reach the per-step code.
add_library(quicksand_pore_triangulation OBJECT triangulation.cpp)
target_include_directories(quicksand_pore_triangulation PRIVATE ${QUICKSAND_PORE_REPO_ROOT})
target_link_libraries(quicksand_pore_triangulation PRIVATE CGAL::CGAL quicksand_warnings)
set_target_properties(quicksand_pore_triangulation PROPERTIES POSITION_INDEPENDENT_CODE ON)

add_library(quicksand_pore STATIC
  cell_graph.cpp
  partition.cpp
  pore_constraint.cpp
  pore_mesh.cpp
  $<TARGET_OBJECTS:quicksand_pore_triangulation>)
target_include_directories(quicksand_pore PUBLIC ${QUICKSAND_PORE_REPO_ROOT})
target_include_directories(quicksand_pore PRIVATE ${METIS_INCLUDE_DIR})
target_link_libraries(quicksand_pore
  PUBLIC OpenMP::OpenMP_CXX
  PRIVATE ${METIS_LIBRARY} CGAL::CGAL quicksand_warnings)
set_target_properties(quicksand_pore PROPERTIES POSITION_INDEPENDENT_CODE ON)
