# Tests of the pore-water constraint, and the mesh-build timing program (built, not a test).
include(GoogleTest)
if(NOT TARGET GTest::gtest_main)
  find_package(GTest REQUIRED)
endif()

add_executable(test_pore
  test_cell_forces.cpp
  test_pore_mesh.cpp
  test_pore_constraint.cpp)
# quicksand_engine for its packing-file reader.
target_link_libraries(test_pore PRIVATE quicksand_pore quicksand_engine quicksand_warnings Eigen3::Eigen
  GTest::gtest_main)
target_compile_definitions(test_pore PRIVATE QUICKSAND_TEST_DATA_DIR="${PROJECT_SOURCE_DIR}/tests/data")
gtest_discover_tests(test_pore)

add_executable(pore_build_timing pore_build_timing.cpp)
target_link_libraries(pore_build_timing PRIVATE quicksand_pore quicksand_engine quicksand_warnings)
