# `import quicksand` (docs/python.md): the engine as a pybind11 extension in the package
# build/python/quicksand/, which `cmake --install` puts into Debian's dist-packages. It wires the
# engine (and, in a VTK build, the snapshot export) like apps/ does, and knows no Qt.
# Debian's interpreter, whose python3-numpy the module and its tests use (not one first on PATH).
if(NOT Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3)
endif()
find_package(Python3 REQUIRED COMPONENTS Interpreter Development.Module)
find_package(pybind11 2.10 REQUIRED CONFIG)

pybind11_add_module(quicksand_python MODULE
  module.cpp
  errors.cpp
  interrupt.cpp
  measures.cpp
  run.cpp
  scene.cpp
  simulation.cpp
  state.cpp)
target_include_directories(quicksand_python PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(quicksand_python PRIVATE quicksand_engine tomlplusplus::tomlplusplus quicksand_warnings)
if(QUICKSAND_USES_VTK)
  target_link_libraries(quicksand_python PRIVATE quicksand_export)
  target_compile_definitions(quicksand_python PRIVATE QUICKSAND_HAS_VTK)
endif()
set(package_dir ${CMAKE_CURRENT_BINARY_DIR}/quicksand)
set_target_properties(quicksand_python PROPERTIES OUTPUT_NAME _quicksand LIBRARY_OUTPUT_DIRECTORY ${package_dir})
# The package's pure-Python part next to the extension, copied at every build.
add_custom_command(TARGET quicksand_python POST_BUILD
  COMMAND ${CMAKE_COMMAND} -E copy_if_different ${CMAKE_CURRENT_SOURCE_DIR}/quicksand/__init__.py ${package_dir}/__init__.py)

set(QUICKSAND_PYTHON_INSTALL_DIR "lib/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/dist-packages"
  CACHE STRING "Where `cmake --install` puts the quicksand package, relative to the prefix")
install(TARGETS quicksand_python LIBRARY DESTINATION ${QUICKSAND_PYTHON_INSTALL_DIR}/quicksand)
install(FILES quicksand/__init__.py DESTINATION ${QUICKSAND_PYTHON_INSTALL_DIR}/quicksand)
