# Headless PNG frames of a run directory (`quicksand render`): reads the VTK files `quicksand run`
# wrote (no engine headers) and renders them offscreen through GLX under Xvfb.
find_package(X11 REQUIRED)
add_library(quicksand_render STATIC
  run_reader.cpp
  series_reader.cpp
  frame.cpp
  x_display.cpp
  headless.cpp
)
target_include_directories(quicksand_render PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(quicksand_render
  PUBLIC VTK::CommonCore VTK::CommonDataModel VTK::RenderingCore
  PRIVATE VTK::IOXML VTK::IOImage VTK::FiltersCore VTK::RenderingOpenGL2 VTK::RenderingFreeType
          VTK::RenderingAnnotation VTK::InteractionStyle X11::X11 quicksand_warnings)
# Without the factory registrations vtkRenderWindow::New() returns null (BUILD-NOTES). Applied to
# the library: its translation units that include the rendering headers register them.
vtk_module_autoinit(TARGETS quicksand_render MODULES VTK::RenderingOpenGL2 VTK::RenderingFreeType
  VTK::InteractionStyle VTK::RenderingCore)
