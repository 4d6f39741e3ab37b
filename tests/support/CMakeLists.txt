# The scenes and helpers the engine's tests share (the 5 kPa packing, seeded velocities, the
# stability scene, the drainage tests' lattice column, Terzaghi's series and the oedometer that
# measures a column against it, a scene's error message), header only; the stability sweep and the
# network and DEM consolidation tools of bench/ use the same scene, column and oedometer, so this
# target is built for the tests and for the benchmarks.
add_library(quicksand_test_support INTERFACE)
target_include_directories(quicksand_test_support INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(quicksand_test_support INTERFACE quicksand_engine)
target_compile_definitions(quicksand_test_support INTERFACE
  QUICKSAND_TEST_DATA="${PROJECT_SOURCE_DIR}/tests/data")
