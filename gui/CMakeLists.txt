# The Qt viewer (`quicksand view`, docs/viewer.md): reads run directories through render/ and
# measures through the vtkfilters module; it never links the engine.
set(CMAKE_AUTOMOC ON)
add_library(quicksand_gui STATIC
  region.cpp
  region_series.cpp
  region_widget.cpp
  grain_pick.cpp
  panel_text.cpp
  series_chart.cpp
  snapshot_prefetch.cpp
  view_state.cpp
  viewer_scene.cpp
  main_window.cpp
)
target_include_directories(quicksand_gui PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(quicksand_gui
  PUBLIC quicksand_render Qt5::Widgets VTK::GUISupportQt
  PRIVATE Quicksand::Filters VTK::RenderingOpenGL2 VTK::FiltersSources VTK::CommonDataModel VTK::InteractionWidgets
          nlohmann_json::nlohmann_json quicksand_warnings)
vtk_module_autoinit(TARGETS quicksand_gui MODULES VTK::RenderingOpenGL2 VTK::InteractionStyle
  VTK::RenderingCore VTK::RenderingFreeType)
