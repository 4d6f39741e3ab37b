# The `quicksand` command wires the parts together.
add_executable(quicksand quicksand.cpp)
target_link_libraries(quicksand PRIVATE quicksand_engine CLI11::CLI11 quicksand_warnings)
if(QUICKSAND_USES_VTK)
  # `run` writes the VTK snapshots, `render` draws PNG frames of a run directory.
  target_sources(quicksand PRIVATE render_command.cpp)
  target_link_libraries(quicksand PRIVATE quicksand_export quicksand_render)
  target_compile_definitions(quicksand PRIVATE QUICKSAND_HAS_VTK)
endif()
install(TARGETS quicksand)
