# The analysis filters as a VTK module (no engine headers: they read any run directory), and the
# same module as a ParaView plugin (docs/architecture.md, "vtkfilters"). VTK, or ParaView's SDK,
# is found by the top level, which also makes the module shared: ParaView loads no static one.
# vtk_module_build's default destinations are built from these.
include(GNUInstallDirs)
vtk_module_scan(
  MODULE_FILES ${CMAKE_CURRENT_SOURCE_DIR}/module/vtk.module
  REQUEST_MODULES Quicksand::Filters
  PROVIDES_MODULES quicksand_filter_modules)
vtk_module_build(
  MODULES ${quicksand_filter_modules}
  INSTALL_HEADERS OFF)

if(QUICKSAND_WITH_PARAVIEW)
  paraview_plugin_scan(
    PLUGIN_FILES ${CMAKE_CURRENT_SOURCE_DIR}/paraview/paraview.plugin
    ENABLE_BY_DEFAULT ON
    PROVIDES_PLUGINS quicksand_plugins)
  paraview_plugin_build(
    PLUGINS ${quicksand_plugins}
    LIBRARY_SUBDIRECTORY "paraview-5.11/plugins"
    ADD_INSTALL_RPATHS ON)
endif()
