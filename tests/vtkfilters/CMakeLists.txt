# The VTK analysis filters (vtkfilters/) against hand-computed values on a tiny assembly.
add_executable(test_vtkfilters
  tiny_assembly.cxx
  stress_test.cxx
  coordination_test.cxx
  window_map_test.cxx)
target_link_libraries(test_vtkfilters PRIVATE
  Quicksand::Filters VTK::CommonDataModel VTK::CommonTransforms GTest::gtest_main quicksand_warnings)
gtest_discover_tests(test_vtkfilters DISCOVERY_TIMEOUT 60)
