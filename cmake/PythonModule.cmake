# The Python module `jointsynth` (tools/python): pybind11 (Debian's pybind11-dev) over the libraries.
# It is one shared object into which the static libraries are linked, so the libraries of voxel/,
# bridge/ and sim/ are compiled position-independent when the module is built (-fPIC instead of
# Debian GCC's default -fPIE); the executables (the CLI, the tests) keep their flags.
# -fno-semantic-interposition keeps GCC inlining and calling our own functions directly under -fPIC
# (nothing outside the module or the executable overrides them), as it does under -fPIE.
#
# Off by default in sanitizer and fuzz builds: an instrumented extension cannot be loaded into an
# uninstrumented python3 without preloading the sanitizer runtimes, and those builds test the C++.
if(JOINTSYNTH_SANITIZE OR JOINTSYNTH_FUZZ)
  set(_jointsynth_python_default OFF)
else()
  set(_jointsynth_python_default ON)
endif()
option(JOINTSYNTH_PYTHON "Build the Python module jointsynth (tools/python: pybind11-dev, python3-dev, python3-numpy)"
       ${_jointsynth_python_default})
if(JOINTSYNTH_PYTHON)
  # At the end of the top directory, once every library exists: PIC for the static libraries of the
  # folders the module links.
  function(_jointsynth_pic_libraries)
    foreach(folder voxel bridge sim)
      set(dirs ${PROJECT_SOURCE_DIR}/${folder})
      while(dirs)
        list(POP_FRONT dirs dir)
        get_property(subdirs DIRECTORY ${dir} PROPERTY SUBDIRECTORIES)
        list(APPEND dirs ${subdirs})
        get_property(targets DIRECTORY ${dir} PROPERTY BUILDSYSTEM_TARGETS)
        foreach(target IN LISTS targets)
          get_target_property(type ${target} TYPE)
          if(type STREQUAL "STATIC_LIBRARY" OR type STREQUAL "OBJECT_LIBRARY")
            set_target_properties(${target} PROPERTIES POSITION_INDEPENDENT_CODE ON)
            target_compile_options(${target} PRIVATE $<$<COMPILE_LANG_AND_ID:CXX,GNU>:-fno-semantic-interposition>)
          endif()
        endforeach()
      endwhile()
    endforeach()
  endfunction()
  cmake_language(DEFER DIRECTORY ${PROJECT_SOURCE_DIR} CALL _jointsynth_pic_libraries)
  # Debian's python3 (where python3-numpy, python3-pytest and python3-matplotlib install), unless the
  # caller names another: a python3 earlier on PATH (pyenv, a venv) lacks them and may be another ABI.
  if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
    set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "The python3 the module is built for and tested with")
  endif()
  find_package(Python3 3.9 COMPONENTS Interpreter Development.Module NumPy)
  jointsynth_require(Python3_Development.Module_FOUND python3-dev)
  jointsynth_require(Python3_NumPy_FOUND python3-numpy)
  find_package(pybind11 2.6 CONFIG QUIET)
  jointsynth_require(pybind11_FOUND pybind11-dev)
endif()
