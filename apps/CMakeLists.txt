# The `quicksand` command wires the parts together.
# The plotting and study scripts, and the modules they import, are embedded in the binary, so
# that the binary alone runs them.
set(QUICKSAND_PYTHON_MODULES liquefaction.py study_scene.py study_metrics.py study_chart.py)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS
             ${CMAKE_CURRENT_SOURCE_DIR}/plot_runs.py ${CMAKE_CURRENT_SOURCE_DIR}/study_speed_accuracy.py)
file(READ ${CMAKE_CURRENT_SOURCE_DIR}/plot_runs.py PLOT_SCRIPT)
file(READ ${CMAKE_CURRENT_SOURCE_DIR}/study_speed_accuracy.py STUDY_SCRIPT)
set(PYTHON_MODULES "")
foreach(module IN LISTS QUICKSAND_PYTHON_MODULES)
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${module})
  file(READ ${CMAKE_CURRENT_SOURCE_DIR}/${module} text)
  string(APPEND PYTHON_MODULES "    {\"${module}\", R\"QUICKSAND_SCRIPT(${text})QUICKSAND_SCRIPT\"},\n")
endforeach()
configure_file(embedded_scripts.hpp.in ${CMAKE_CURRENT_BINARY_DIR}/embedded_scripts.hpp @ONLY)

add_executable(quicksand quicksand.cpp embedded_python.cpp plot_command.cpp study_command.cpp)
target_include_directories(quicksand PRIVATE ${CMAKE_CURRENT_BINARY_DIR})
target_link_libraries(quicksand PRIVATE quicksand_engine CLI11::CLI11 quicksand_warnings)
if(QUICKSAND_USES_VTK)
  # `run` writes the VTK snapshots, `render` draws PNG frames of a run directory.
  target_sources(quicksand PRIVATE render_command.cpp)
  target_link_libraries(quicksand PRIVATE quicksand_export quicksand_render)
  target_compile_definitions(quicksand PRIVATE QUICKSAND_HAS_VTK)
endif()
if(TARGET quicksand_catalyst)
  # `run --catalyst`: ParaView Catalyst in situ (catalyst/).
  target_link_libraries(quicksand PRIVATE quicksand_catalyst)
  target_compile_definitions(quicksand PRIVATE QUICKSAND_HAS_CATALYST)
endif()
if(QUICKSAND_BUILDS_VIEWER)
  # `view` opens the Qt viewer (gui/).
  target_sources(quicksand PRIVATE view_command.cpp)
  target_link_libraries(quicksand PRIVATE quicksand_gui)
  target_compile_definitions(quicksand PRIVATE QUICKSAND_HAS_VIEWER)
endif()
if(QUICKSAND_USES_MPI)
  # `mpirun -np K quicksand run`: the ranks' Comm (engine/mpi).
  target_link_libraries(quicksand PRIVATE quicksand_mpi)
  target_compile_definitions(quicksand PRIVATE QUICKSAND_HAS_MPI)
endif()
install(TARGETS quicksand)
