# `cmake --install build [--prefix P]` and `cpack -G DEB` (docs/install.md): the CLI in bin/, the
# Python module where Debian's python3 finds it (tools/python/CMakeLists.txt), the bundled scenes in
# share/jointsynth/scenes and the documentation in share/doc/jointsynth. Nothing is needed from the
# build or source tree afterwards.
include(GNUInstallDirs)
install(TARGETS jointsynth RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT cli)
install(DIRECTORY scenes/ DESTINATION ${CMAKE_INSTALL_DATADIR}/jointsynth/scenes COMPONENT data)
install(FILES README.md DESTINATION ${CMAKE_INSTALL_DOCDIR} COMPONENT data)
if(EXISTS ${PROJECT_SOURCE_DIR}/docs)
  install(DIRECTORY docs/ DESTINATION ${CMAKE_INSTALL_DOCDIR} COMPONENT data)
endif()

# The Debian package. Depends: what dpkg-shlibdeps finds for every linked library of the CLI and
# the module, plus what is loaded at run time rather than linked: python3 and numpy for the module,
# OSMesa and FFmpeg (bridge/render loads them on first use), PLplot's cairo driver and the caption
# font. Those packages are looked up with `dpkg -S` on the files this build uses.
set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME jointsynth)
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "Predicts how a joint moves from a single scan (subtalar joint synthesis)")
set(CPACK_PACKAGE_CONTACT "jointsynth developers <jointsynth@localhost>")
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_STRIP_FILES ON)
# gzip: a few seconds on CI's two cores (xz takes minutes on ~60 MB of binaries).
set(CPACK_DEBIAN_COMPRESSION_TYPE gzip)
set(_jointsynth_runtime_packages "")
function(_jointsynth_owner out file)
  get_filename_component(real "${file}" REALPATH)
  execute_process(COMMAND dpkg-query -S "${real}" OUTPUT_VARIABLE owner RESULT_VARIABLE rc ERROR_QUIET)
  if(rc EQUAL 0)
    string(REGEX REPLACE "^([^:,]+).*" "\\1" owner "${owner}")
    set(${out} "${owner}" PARENT_SCOPE)
  else()
    set(${out} "" PARENT_SCOPE)
  endif()
endfunction()
foreach(pkg OSMESA LIBAVFORMAT LIBAVCODEC LIBSWSCALE LIBAVUTIL)
  list(GET ${pkg}_LINK_LIBRARIES 0 _library)
  _jointsynth_owner(_owner "${_library}")
  if(_owner)
    list(APPEND _jointsynth_runtime_packages ${_owner})
  endif()
endforeach()
_jointsynth_owner(_owner "${JOINTSYNTH_CAPTION_FONT}")
if(_owner)
  list(APPEND _jointsynth_runtime_packages ${_owner})
endif()
list(APPEND _jointsynth_runtime_packages plplot-driver-cairo)
if(JOINTSYNTH_PYTHON)
  math(EXPR _next_minor "${Python3_VERSION_MINOR} + 1")
  list(APPEND _jointsynth_runtime_packages
    "python3 (>= ${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR})"
    "python3 (<< ${Python3_VERSION_MAJOR}.${_next_minor})" python3-numpy)
endif()
list(REMOVE_DUPLICATES _jointsynth_runtime_packages)
list(JOIN _jointsynth_runtime_packages ", " CPACK_DEBIAN_PACKAGE_DEPENDS)
include(CPack)
