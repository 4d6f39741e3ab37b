# The VTK analysis filters (vtkfilters/) against hand-computed values on a tiny assembly.
add_executable(test_vtkfilters
  tiny_assembly.cxx
  stress_test.cxx
  coordination_test.cxx
  window_map_test.cxx)
target_link_libraries(test_vtkfilters PRIVATE
  Quicksand::Filters VTK::CommonDataModel VTK::CommonTransforms GTest::gtest_main quicksand_warnings)
gtest_discover_tests(test_vtkfilters DISCOVERY_TIMEOUT 60)

# The ParaView plugin, headless: pvbatch loads it and applies the filters to the tiny assembly
# written as .vtp files, then renders under Xvfb.
add_executable(write_tiny_assembly write_tiny_assembly.cxx tiny_assembly.cxx)
target_link_libraries(write_tiny_assembly PRIVATE VTK::CommonDataModel VTK::IOXML quicksand_warnings)
set(tiny_snapshot ${CMAKE_CURRENT_BINARY_DIR}/tiny_snapshot)
add_test(NAME vtkfilters.write_tiny_snapshot COMMAND write_tiny_assembly ${tiny_snapshot})
set_tests_properties(vtkfilters.write_tiny_snapshot PROPERTIES FIXTURES_SETUP tiny_snapshot)
find_program(PVBATCH pvbatch REQUIRED)
find_program(XVFB_RUN xvfb-run REQUIRED)
add_test(NAME vtkfilters.paraview_plugin
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run_pvbatch.sh ${CMAKE_CURRENT_SOURCE_DIR}/plugin_test.py
    $<TARGET_FILE:QuicksandFilters> ${tiny_snapshot}/grains.vtp ${tiny_snapshot}/contacts.vtp
    ${tiny_snapshot}/plugin.png)
set_tests_properties(vtkfilters.paraview_plugin PROPERTIES
  FIXTURES_REQUIRED tiny_snapshot TIMEOUT 120 PASS_REGULAR_EXPRESSION "plugin test passed")
