# The Python module `jointsynth` (tools/README.md, docs/python.md): the pure-Python package in
# jointsynth/ and its C++ half _jointsynth (pybind11). In the build tree the package is assembled in
# ${CMAKE_CURRENT_BINARY_DIR}/jointsynth (PYTHONPATH=build/tools/python); `cmake --install` puts it in
# JOINTSYNTH_PYTHON_INSTALL_DIR (cmake/Install.cmake).
# NO_EXTRAS: no link-time optimisation (it would redo the whole static libraries at every link) and
# no stripping here; install strips.
pybind11_add_module(jointsynth_python MODULE NO_EXTRAS module.cc studies.cc)
set_target_properties(jointsynth_python PROPERTIES
  OUTPUT_NAME _jointsynth
  LIBRARY_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/jointsynth
  CXX_VISIBILITY_PRESET hidden
  VISIBILITY_INLINES_HIDDEN ON)
target_include_directories(jointsynth_python PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(jointsynth_python PRIVATE jointsynth::sim jointsynth_warnings)
# The pure-Python files, copied beside the extension (configure_file re-copies them when they change).
set(jointsynth_python_files __init__.py __init__.pyi _error.py _tables.py py.typed)
foreach(file IN LISTS jointsynth_python_files)
  configure_file(jointsynth/${file} ${CMAKE_CURRENT_BINARY_DIR}/jointsynth/${file} COPYONLY)
endforeach()

# Installed where Debian's python3 finds packages: <prefix>/lib/python3.X/dist-packages is on its
# sys.path for both /usr/local (cmake --install's default) and /usr (the .deb).
set(JOINTSYNTH_PYTHON_INSTALL_DIR "lib/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/dist-packages"
    CACHE STRING "Where the jointsynth package is installed, relative to the prefix")
install(TARGETS jointsynth_python LIBRARY DESTINATION ${JOINTSYNTH_PYTHON_INSTALL_DIR}/jointsynth COMPONENT python)
list(TRANSFORM jointsynth_python_files PREPEND jointsynth/ OUTPUT_VARIABLE jointsynth_python_sources)
install(FILES ${jointsynth_python_sources} DESTINATION ${JOINTSYNTH_PYTHON_INSTALL_DIR}/jointsynth COMPONENT python)
