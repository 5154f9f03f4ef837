# jointsynth_add_room(SOURCES file.cc... [PUBLIC target...] [PRIVATE target...])
#
# One room (docs/development.md: one library per folder of a top folder) from the CMakeLists.txt in its folder:
# the folder <top>/<room> gives the library jointsynth_<top>_<room> and its alias
# jointsynth::<top>::<room>. The repository root is its PUBLIC include directory (code includes
# "voxel/base/grid.h"); PUBLIC lists the rooms and libraries its headers need, PRIVATE those only its
# .cc files use. jointsynth_warnings is linked PRIVATE, first, so the warnings apply to our own code.
function(jointsynth_add_room)
  cmake_parse_arguments(ARG "" "" "SOURCES;PUBLIC;PRIVATE" ${ARGN})
  if(ARG_UNPARSED_ARGUMENTS OR NOT ARG_SOURCES)
    message(FATAL_ERROR "jointsynth_add_room(SOURCES ... [PUBLIC ...] [PRIVATE ...]): got '${ARGN}'")
  endif()
  file(RELATIVE_PATH folder "${PROJECT_SOURCE_DIR}" "${CMAKE_CURRENT_SOURCE_DIR}")
  string(REPLACE "/" ";" parts "${folder}")
  list(LENGTH parts depth)
  if(NOT depth EQUAL 2)
    message(FATAL_ERROR "jointsynth_add_room: ${folder} is not a room (a folder <top>/<room>)")
  endif()
  list(GET parts 0 top)
  list(GET parts 1 room)
  set(target jointsynth_${top}_${room})
  add_library(${target} ${ARG_SOURCES})
  add_library(jointsynth::${top}::${room} ALIAS ${target})
  target_include_directories(${target} PUBLIC ${PROJECT_SOURCE_DIR})
  target_link_libraries(${target} PUBLIC ${ARG_PUBLIC} PRIVATE jointsynth_warnings ${ARG_PRIVATE})
endfunction()
