# The pytest suites (Debian's python3-pytest and python3-numpy), one ctest per file so that -j2 runs
# them side by side: the OpenSim export's independent reader (tests/sim/run/opensim_export_test.py;
# it runs the CLI). They run Debian's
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
function(jointsynth_add_pytest name file)
  add_test(NAME ${name}
           COMMAND ${jointsynth_test_python} -m pytest -q -p no:cacheprovider --tb=short ${file}
           WORKING_DIRECTORY ${PROJECT_BINARY_DIR})
  set_tests_properties(${name} PROPERTIES LABELS unit TIMEOUT 600 ENVIRONMENT "${jointsynth_pytest_env}")
endfunction()

jointsynth_add_pytest(opensim_export_reader ${CMAKE_CURRENT_SOURCE_DIR}/sim/run/opensim_export_test.py)

