# ParaView Catalyst in situ (docs/catalyst.md): a run's state handed to a Catalyst script every k
# steps, as the snapshot's datasets (export/), without files. ParaView route only.
add_library(quicksand_catalyst STATIC catalyst_pipeline.cpp)
target_include_directories(quicksand_catalyst PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(quicksand_catalyst
  PUBLIC quicksand_engine VTK::CommonCore
  PRIVATE quicksand_export ParaView::PythonCatalyst ParaView::Catalyst VTK::CommonDataModel VTK::PythonInterpreter quicksand_warnings)
