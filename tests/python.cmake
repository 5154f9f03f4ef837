# The pytest suites (Debian's python3-pytest and python3-numpy), one ctest per file so that -j2 runs
# them side by side: the OpenSim export's independent reader (tests/sim/run/opensim_export_test.py;
# it runs the CLI), VTK's readers on the surface export (tests/sim/run/vtk_export_test.py;
# it runs the CLI) and, with the Python module (JOINTSYNTH_PYTHON), the module's own
# (tests/tools/python) and the install and package tests (tests/install). They run Debian's
# /usr/bin/python3, where those packages install (a python3 earlier on PATH may lack them). Left out
# of sanitizer builds: those test the C++.
if(JOINTSYNTH_SANITIZE)
  return()
endif()
if(EXISTS /usr/bin/python3)
  set(jointsynth_test_python /usr/bin/python3)
else()
  set(jointsynth_test_python ${Python3_EXECUTABLE})
endif()
set(jointsynth_pytest_env
  "JOINTSYNTH_EXE=$<TARGET_FILE:jointsynth>"
  "JOINTSYNTH_SOURCE_DIR=${PROJECT_SOURCE_DIR}"
  "MPLBACKEND=Agg")
if(JOINTSYNTH_PYTHON)
  list(APPEND jointsynth_pytest_env "PYTHONPATH=${PROJECT_BINARY_DIR}/tools/python")
endif()
function(jointsynth_add_pytest name file)
  add_test(NAME ${name}
           COMMAND ${jointsynth_test_python} -m pytest -q -p no:cacheprovider --tb=short ${file}
           WORKING_DIRECTORY ${PROJECT_BINARY_DIR})
  set_tests_properties(${name} PROPERTIES LABELS unit TIMEOUT 600 ENVIRONMENT "${jointsynth_pytest_env}")
endfunction()

jointsynth_add_pytest(opensim_export_reader ${CMAKE_CURRENT_SOURCE_DIR}/sim/run/opensim_export_test.py)
jointsynth_add_pytest(vtk_export_reader ${CMAKE_CURRENT_SOURCE_DIR}/sim/run/vtk_export_test.py)

if(JOINTSYNTH_PYTHON)
  foreach(suite tables scene simulate studies export docs)
    jointsynth_add_pytest(python_${suite} ${CMAKE_CURRENT_SOURCE_DIR}/tools/python/test_${suite}.py)
  endforeach()
  # The installed tree and the Debian package (cmake/Install.cmake): no build or source tree needed.
  add_test(NAME install_prefix
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/install/install_test.sh ${PROJECT_BINARY_DIR} ${Python3_EXECUTABLE})
  set_tests_properties(install_prefix PROPERTIES LABELS unit TIMEOUT 600)
  add_test(NAME package_deb
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/install/package_test.sh ${PROJECT_BINARY_DIR} ${Python3_EXECUTABLE})
  set_tests_properties(package_deb PROPERTIES LABELS package TIMEOUT 900 SKIP_RETURN_CODE 77)
endif()
