# The `quicksand` command wires the parts together.
# The plotting script is embedded in the binary, so that the binary alone makes the plots.
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/plot_runs.py)
file(READ ${CMAKE_CURRENT_SOURCE_DIR}/plot_runs.py PLOT_SCRIPT)
configure_file(plot_script.hpp.in ${CMAKE_CURRENT_BINARY_DIR}/plot_script.hpp @ONLY)

add_executable(quicksand quicksand.cpp plot_command.cpp)
target_include_directories(quicksand PRIVATE ${CMAKE_CURRENT_BINARY_DIR})
target_link_libraries(quicksand PRIVATE quicksand_engine CLI11::CLI11 quicksand_warnings)
if(QUICKSAND_USES_VTK)
  # `run` writes the VTK snapshots, `render` draws PNG frames of a run directory.
  target_sources(quicksand PRIVATE render_command.cpp)
  target_link_libraries(quicksand PRIVATE quicksand_export quicksand_render)
  target_compile_definitions(quicksand PRIVATE QUICKSAND_HAS_VTK)
endif()
install(TARGETS quicksand)
