# Tests of the pore-water constraint (engine/pore), built like the engine's (quicksand_test).
quicksand_test(test_pore test_cell_forces.cpp test_pore_mesh.cpp test_pore_constraint.cpp test_drainage.cpp
               test_remesh.cpp)
target_link_libraries(test_pore PRIVATE quicksand_pore Eigen3::Eigen)
