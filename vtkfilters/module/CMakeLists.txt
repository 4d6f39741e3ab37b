vtk_module_add_module(Quicksand::Filters
  CLASSES
    vtkQuicksandCoordination
    vtkQuicksandPoreWater
    vtkQuicksandStress
    vtkQuicksandWindowMap
  SOURCES
    quicksandArrays.cxx
    quicksandContactCounts.cxx
    quicksandContactStress.cxx
    quicksandRegion.cxx
  PRIVATE_HEADERS
    quicksandArrays.h
    quicksandContactCounts.h
    quicksandContactStress.h
    quicksandDeterministicSum.h
    quicksandRegion.h)
# Warnings as the rest of the project; C++20 from the top level.
vtk_module_compile_options(Quicksand::Filters PRIVATE -Wall -Wextra -Wpedantic -Wshadow)
