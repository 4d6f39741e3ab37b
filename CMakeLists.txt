cmake_minimum_required(VERSION 3.24)
# C as well as CXX: HDF5's (and later VTK's) package lookup try-compiles a C file.
project(Quicksand VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(QUICKSAND_BUILD_TESTS "Build the GoogleTest suite" ON)
option(QUICKSAND_BUILD_BENCH "Build the Google Benchmark and whole-run benchmarks" ON)
option(QUICKSAND_NATIVE "Tune for the building machine's CPU (-march=native): the contact batch loop runs 2x faster with AVX-512 than with SSE2" ON)
# Parts that depend on VTK, ParaView or Qt (docs/architecture.md, "Build routes").
option(QUICKSAND_WITH_VTK "Build the run-directory export and the VTK analysis filters" OFF)
option(QUICKSAND_WITH_PARAVIEW "Build vtkfilters as a ParaView 5.11 plugin (implies VTK from ParaView's SDK)" OFF)
option(QUICKSAND_WITH_QT "Build the optional Qt viewer (needs VTK)" OFF)

add_library(quicksand_warnings INTERFACE)
target_compile_options(quicksand_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow)
if(QUICKSAND_NATIVE)
  add_compile_options(-march=native)
endif()

find_package(OpenMP REQUIRED COMPONENTS CXX)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(tomlplusplus REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(CLI11 REQUIRED)
# The serial HDF5 flavour; a ParaView-SDK tree switches to the MPI one (BUILD-NOTES, route 1).
set(HDF5_PREFER_PARALLEL ${QUICKSAND_WITH_PARAVIEW})
find_package(HDF5 REQUIRED COMPONENTS C)

if(QUICKSAND_WITH_PARAVIEW)
  # Route 1 (BUILD-NOTES): ParaView's SDK, whose VTK 9.2 provides every VTK:: target.
  find_package(ParaView 5.11 REQUIRED)
elseif(QUICKSAND_WITH_VTK)
  find_package(VTK REQUIRED COMPONENTS CommonCore CommonDataModel CommonExecutionModel CommonTransforms)
endif()

add_subdirectory(engine)
if(QUICKSAND_WITH_VTK OR QUICKSAND_WITH_PARAVIEW)
  add_subdirectory(vtkfilters)
endif()
if(QUICKSAND_WITH_QT)
  add_subdirectory(gui)
endif()
add_subdirectory(apps)

if(QUICKSAND_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(QUICKSAND_BUILD_BENCH)
  add_subdirectory(bench)
endif()
