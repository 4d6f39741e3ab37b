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
option(QUICKSAND_NATIVE "Compile the engine for the building machine's CPU only (-march=native); off, the contact kernel is compiled for several x86-64 levels and picked at run time" OFF)
# Parts that depend on VTK, ParaView or Qt (docs/architecture.md, "Build routes"). The project's
# build (scripts/setup.sh, CI) is route 1 of BUILD-NOTES: one tree on ParaView 5.11's SDK, whose
# VTK 9.2 every VTK target uses. Without either option nothing uses VTK.
option(QUICKSAND_WITH_PARAVIEW "Use ParaView 5.11's SDK (its VTK) for the export, render and filters, and build the plugin" OFF)
option(QUICKSAND_WITH_VTK "Without ParaView: the export, render and filters on the system VTK 9.1" OFF)
option(QUICKSAND_WITH_PYTHON "Build the Python module (`import quicksand`, pybind11)" ON)
option(QUICKSAND_WITH_QT "Build the Qt viewer (`quicksand view`) on the ParaView route when Qt 5 is found" ON)
set(QUICKSAND_USES_VTK OFF)
if(QUICKSAND_WITH_PARAVIEW OR QUICKSAND_WITH_VTK)
  set(QUICKSAND_USES_VTK ON)
endif()
if(QUICKSAND_USES_VTK)
  # A ParaView plugin is a shared library loaded at run time: it cannot be built from static parts.
  set(BUILD_SHARED_LIBS ON)
endif()

add_library(quicksand_warnings INTERFACE)
target_compile_options(quicksand_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow)
# The engine's instruction sets (engine/core/kernel_targets.hpp). Only the engine's own code gets
# them: the plugin, the viewer and the tests stay portable whatever the option.
add_library(quicksand_cpu INTERFACE)
# Without fused multiply-add the x86-64 levels compute the same bits (one result on every machine).
target_compile_options(quicksand_cpu INTERFACE -ffp-contract=off)
if(QUICKSAND_NATIVE)
  target_compile_options(quicksand_cpu INTERFACE -march=native)
elseif(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_SYSTEM_PROCESSOR MATCHES "^(x86_64|AMD64)$")
  target_compile_definitions(quicksand_cpu INTERFACE QUICKSAND_DISPATCH)
endif()

find_package(OpenMP REQUIRED COMPONENTS CXX)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(tomlplusplus REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(CLI11 REQUIRED)
# The serial HDF5 flavour; a ParaView-SDK tree switches to the OpenMPI one, which ParaView's VTK
# links: two HDF5 libraries in one process would clash (BUILD-NOTES, route 1).
set(HDF5_PREFER_PARALLEL ${QUICKSAND_WITH_PARAVIEW})
find_package(HDF5 REQUIRED COMPONENTS C)
# What links HDF5 links this: the parallel HDF5 headers include mpi.h, so MPI comes along.
add_library(quicksand_hdf5 INTERFACE)
target_link_libraries(quicksand_hdf5 INTERFACE HDF5::HDF5)
if(HDF5_IS_PARALLEL)
  find_package(MPI REQUIRED COMPONENTS C)
  target_link_libraries(quicksand_hdf5 INTERFACE MPI::MPI_C)
endif()

# Distributed runs (`mpirun -np K quicksand ...`, docs/architecture.md "Ranks") on the MPI found
# (Debian's OpenMPI, the one ParaView's HDF5 links); without it every part but engine/mpi builds.
option(QUICKSAND_WITH_MPI "Build the MPI parts where MPI is found" ON)
set(QUICKSAND_USES_MPI OFF)
if(QUICKSAND_WITH_MPI)
  find_package(MPI COMPONENTS C)
  if(MPI_C_FOUND)
    set(QUICKSAND_USES_MPI ON)
  else()
    message(STATUS "MPI not found: building without distributed runs")
  endif()
endif()

if(QUICKSAND_WITH_PARAVIEW)
  # Without COMPONENTS: ParaView's config then finds every dependency of its VTK modules itself
  # (the -dev packages of scripts/packages.txt), and defines the VTK:: targets.
  find_package(ParaView 5.11 REQUIRED)
  if(NOT HDF5_IS_PARALLEL)
    message(FATAL_ERROR "QUICKSAND_WITH_PARAVIEW needs the OpenMPI HDF5 (libhdf5-mpi-dev) that "
      "ParaView's VTK links; found the serial one: ${HDF5_C_LIBRARIES}")
  endif()
elseif(QUICKSAND_WITH_VTK)
  # Plain Debian VTK 9.1 (libvtk9-dev), which links the serial HDF5.
  find_package(VTK 9.1 REQUIRED COMPONENTS CommonCore CommonDataModel CommonExecutionModel
    CommonTransforms IOXML FiltersCore
    FiltersGeneral RenderingCore RenderingOpenGL2 RenderingFreeType RenderingAnnotation
    InteractionStyle IOImage)
endif()

if(QUICKSAND_WITH_PYTHON)
  # The module is a shared object: the static engine it links must be position independent.
  set(CMAKE_POSITION_INDEPENDENT_CODE ON)
endif()
add_subdirectory(engine)
if(QUICKSAND_USES_VTK)
  add_subdirectory(export)
  add_subdirectory(render)
  add_subdirectory(vtkfilters)
endif()
if(QUICKSAND_WITH_PARAVIEW)
  add_subdirectory(catalyst)
endif()
# The viewer needs the QVTKOpenGLNativeWidget of ParaView's VTK and Debian's Qt 5.
set(QUICKSAND_BUILDS_VIEWER OFF)
if(QUICKSAND_WITH_QT AND QUICKSAND_WITH_PARAVIEW)
  find_package(Qt5 5.15 QUIET COMPONENTS Widgets Test)
  if(Qt5_FOUND AND TARGET VTK::GUISupportQt)
    set(QUICKSAND_BUILDS_VIEWER ON)
    add_subdirectory(gui)
  else()
    message(STATUS "Qt 5 (Widgets, Test) or VTK::GUISupportQt not found: building without the viewer")
  endif()
endif()
add_subdirectory(apps)
if(QUICKSAND_WITH_PYTHON)
  add_subdirectory(python)
endif()

if(QUICKSAND_BUILD_TESTS OR QUICKSAND_BUILD_BENCH)
  add_subdirectory(tests/support)
endif()
if(QUICKSAND_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(QUICKSAND_BUILD_BENCH)
  add_subdirectory(bench)
endif()
