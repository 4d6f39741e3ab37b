# The run directory's VTK part (docs/run_directory.md): datasets built from the engine's state and
# written as XML files with a .vtm per snapshot and run.pvd. Engine + VTK IO only; apps link it.
add_library(quicksand_export STATIC
  datasets.cpp
  run_snapshots.cpp
  snapshot_writer.cpp
)
target_include_directories(quicksand_export PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(quicksand_export
  PUBLIC quicksand_engine VTK::CommonCore VTK::CommonDataModel
  PRIVATE VTK::IOXML quicksand_warnings)
