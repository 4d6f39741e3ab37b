# The Quicksand::Filters module, already built by ../CMakeLists.txt, wrapped for ParaView: one
# library serves the C++ tests and the plugin.
paraview_add_plugin(QuicksandFilters
  REQUIRED_ON_SERVER
  VERSION "${PROJECT_VERSION}"
  MODULES Quicksand::Filters
  SERVER_MANAGER_XML QuicksandFilters.xml
  # The documentation generator needs Qt's xmlpatterns tools, not installed (BUILD-NOTES).
  XML_DOCUMENTATION OFF)
