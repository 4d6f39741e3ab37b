# The pore-water constraint (docs/physics.md section 3): Delaunay cells (CGAL), parts (METIS), forces.
find_package(CGAL REQUIRED)
# Debian's METIS ships neither a CMake config nor a pkg-config file.
find_path(METIS_INCLUDE_DIR metis.h REQUIRED)
find_library(METIS_LIBRARY metis REQUIRED)

# CGAL's Delaunay in its own object library: it is the one slow translation unit, and CGAL's
# -frounding-math should not reach the per-step code.
add_library(quicksand_pore_triangulation OBJECT triangulation.cpp)
target_include_directories(quicksand_pore_triangulation PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(quicksand_pore_triangulation PRIVATE CGAL::CGAL quicksand_warnings)

add_library(quicksand_pore STATIC
  cell_graph.cpp
  drainage.cpp
  partition.cpp
  pore_constraint.cpp
  pore_mesh.cpp
  remesh.cpp
  tet_overlap.cpp)
target_include_directories(quicksand_pore PUBLIC ${PROJECT_SOURCE_DIR})
target_include_directories(quicksand_pore PRIVATE ${METIS_INCLUDE_DIR})
# Linking the object library adds its objects and CGAL's libraries (GMP, MPFR), not its flags.
target_link_libraries(quicksand_pore
  PUBLIC OpenMP::OpenMP_CXX Eigen3::Eigen
  PRIVATE quicksand_pore_triangulation ${METIS_LIBRARY} quicksand_warnings quicksand_cpu)
