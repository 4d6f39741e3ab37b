# The VTK analysis filters (vtkfilters/) against hand-computed values on a tiny assembly.
add_executable(test_vtkfilters
  tiny_assembly.cxx
  stress_test.cxx
  coordination_test.cxx
  pore_water_test.cxx
  window_map_test.cxx)
target_link_libraries(test_vtkfilters PRIVATE
  Quicksand::Filters VTK::CommonDataModel VTK::CommonTransforms GTest::gtest_main quicksand_warnings)
gtest_discover_tests(test_vtkfilters DISCOVERY_TIMEOUT 60)

# The ParaView plugin, headless: pvbatch loads it, opens a run directory and checks the filters
# against its expected.json, then renders under Xvfb.
find_program(PVBATCH pvbatch REQUIRED)
find_program(XVFB_RUN xvfb-run REQUIRED)
function(quicksand_plugin_test name run_dir fixture)
  add_test(NAME ${name}
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run_pvbatch.sh ${CMAKE_CURRENT_SOURCE_DIR}/plugin_test.py
      $<TARGET_FILE:QuicksandFilters> ${run_dir}/run.pvd ${run_dir}/expected.json
      ${run_dir}/plugin.png)
  # RUN_SERIAL: beside another test's load, pvbatch's X connections failed on every try in two CI
  # runs in a row ("bad X server connection"), while alone they passed every time.
  set_tests_properties(${name} PROPERTIES
    FIXTURES_REQUIRED ${fixture} TIMEOUT 120 PASS_REGULAR_EXPRESSION "plugin test passed" RUN_SERIAL TRUE)
endfunction()

# The tiny assembly as a run directory, with its hand-computed values.
add_executable(write_tiny_assembly write_tiny_assembly.cxx tiny_assembly.cxx)
target_link_libraries(write_tiny_assembly PRIVATE
  VTK::CommonDataModel VTK::IOXML nlohmann_json::nlohmann_json quicksand_warnings)
set(tiny_run ${CMAKE_CURRENT_BINARY_DIR}/tiny_run)
add_test(NAME vtkfilters.write_tiny_run COMMAND write_tiny_assembly ${tiny_run})
set_tests_properties(vtkfilters.write_tiny_run PROPERTIES FIXTURES_SETUP tiny_run)
quicksand_plugin_test(vtkfilters.paraview_plugin_tiny ${tiny_run} tiny_run)

# The filters against the engine's own measurements on a state the engine wrote (the snapshot
# writer of export/), in C++ and in ParaView.
add_library(quicksand_engine_run STATIC engine_run.cpp)
target_link_libraries(quicksand_engine_run PUBLIC quicksand_export PRIVATE quicksand_test_support quicksand_warnings)
add_executable(test_vtkfilters_engine engine_crosscheck_test.cxx)
target_link_libraries(test_vtkfilters_engine PRIVATE
  quicksand_engine_run Quicksand::Filters VTK::IOXML GTest::gtest_main quicksand_warnings)
gtest_discover_tests(test_vtkfilters_engine DISCOVERY_TIMEOUT 60 PROPERTIES ENVIRONMENT OMP_NUM_THREADS=1)  # as quicksand_test

add_executable(write_engine_run write_engine_run.cxx)
target_link_libraries(write_engine_run PRIVATE
  quicksand_engine_run nlohmann_json::nlohmann_json quicksand_warnings)
set(engine_run ${CMAKE_CURRENT_BINARY_DIR}/engine_run)
add_test(NAME vtkfilters.write_engine_run COMMAND write_engine_run ${engine_run})
set_tests_properties(vtkfilters.write_engine_run PROPERTIES FIXTURES_SETUP engine_run)
quicksand_plugin_test(vtkfilters.paraview_plugin_engine_run ${engine_run} engine_run)
