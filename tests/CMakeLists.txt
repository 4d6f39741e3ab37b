find_package(GTest REQUIRED)
include(GoogleTest)

# One executable per test file; the data folder (packings, scenes) is passed as a definition.
function(quicksand_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE quicksand_engine GTest::gtest_main quicksand_warnings)
  target_compile_definitions(${name} PRIVATE QUICKSAND_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 120)
endfunction()

# Engine physics (PHYSICS.md sections 1-2).

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/pore/CMakeLists.txt AND TARGET quicksand_pore)
  add_subdirectory(pore)
endif()
