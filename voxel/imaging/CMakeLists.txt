# jointsynth::voxel::imaging — volumes, their IO, PNG images (png_io, the one PNG path) (ITK, the only ITK user), reformatting, resampling, label bodies, the scan phantom.
jointsynth_add_room(
  SOURCES
    label_body.cc
    png_io.cc
    reformat.cc
    resample.cc
    scan_phantom.cc
    volume_io.cc
  PUBLIC jointsynth::voxel::support
  PRIVATE ZLIB::ZLIB PNG::PNG)
# ITK's headers only for volume_io_itk.cc (as -isystem on that one file: ITK bundles an Eigen 3.3
# that must not meet the system Eigen 3.4); its libraries PRIVATE, so no other target sees ITK.
set(jointsynth_itk_isystem "")
foreach(dir IN LISTS ITK_INCLUDE_DIRS)
  if(NOT dir STREQUAL "/usr/include" AND NOT dir IN_LIST jointsynth_itk_dirs)
    list(APPEND jointsynth_itk_dirs "${dir}")
    list(APPEND jointsynth_itk_isystem -isystem "${dir}")
  endif()
endforeach()
if(NOT JOINTSYNTH_FUZZ)
  target_sources(jointsynth_voxel_imaging PRIVATE volume_io_itk.cc)
  set_source_files_properties(volume_io_itk.cc PROPERTIES COMPILE_OPTIONS "${jointsynth_itk_isystem}")
else()
  # The fuzz build (clang): Debian's ITK 5.2 headers accept only the compiler ITK was built with
  # (itk_compiler_detection.h: "Unsupported compiler"), so this one file is compiled by g++,
  # uninstrumented; it includes only ITK and the standard library (volume_io_itk.h).
  find_program(JOINTSYNTH_ITK_GXX NAMES g++ g++-12 REQUIRED)
  set(itk_object "${CMAKE_CURRENT_BINARY_DIR}/volume_io_itk_gxx.o")
  add_custom_command(OUTPUT "${itk_object}"
    COMMAND "${JOINTSYNTH_ITK_GXX}" -std=c++20 -O1 -g1 -fPIC -I "${PROJECT_SOURCE_DIR}" ${jointsynth_itk_isystem}
            -MD -MF "${itk_object}.d" -c "${CMAKE_CURRENT_SOURCE_DIR}/volume_io_itk.cc" -o "${itk_object}"
    DEPENDS volume_io_itk.cc volume_io_itk.h
    DEPFILE "${itk_object}.d"
    COMMENT "Building volume_io_itk.cc with g++ (ITK's headers reject clang)"
    VERBATIM)
  target_sources(jointsynth_voxel_imaging PRIVATE "${itk_object}")
  set_source_files_properties("${itk_object}" PROPERTIES EXTERNAL_OBJECT TRUE GENERATED TRUE)
endif()
foreach(lib IN LISTS ITK_LIBRARIES)  # LINK_ONLY (CMP0131): link, without ITK's include directories
  target_link_libraries(jointsynth_voxel_imaging PRIVATE "$<LINK_ONLY:${lib}>")
endforeach()
