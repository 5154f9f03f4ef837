# jointsynth::voxel::imaging — volumes, their IO, PNG images (png_io, the one PNG path) (ITK, the only ITK user), reformatting, resampling, label bodies, the scan phantom.
add_library(jointsynth_voxel_imaging
  label_body.cc
  png_io.cc
  reformat.cc
  resample.cc
  scan_phantom.cc
  volume_io.cc
  volume_io_itk.cc
)
add_library(jointsynth::voxel::imaging ALIAS jointsynth_voxel_imaging)
target_include_directories(jointsynth_voxel_imaging PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(jointsynth_voxel_imaging
  PUBLIC jointsynth::voxel::base
  PRIVATE jointsynth_warnings ZLIB::ZLIB PNG::PNG)
# ITK's headers only for volume_io_itk.cc (as -isystem on that one file: ITK bundles an Eigen 3.3
# that must not meet the system Eigen 3.4); its libraries PRIVATE, so no other target sees ITK.
set(jointsynth_itk_isystem "")
foreach(dir IN LISTS ITK_INCLUDE_DIRS)
  if(NOT dir STREQUAL "/usr/include" AND NOT dir IN_LIST jointsynth_itk_dirs)
    list(APPEND jointsynth_itk_dirs "${dir}")
    list(APPEND jointsynth_itk_isystem -isystem "${dir}")
  endif()
endforeach()
set_source_files_properties(volume_io_itk.cc PROPERTIES COMPILE_OPTIONS "${jointsynth_itk_isystem}")
foreach(lib IN LISTS ITK_LIBRARIES)  # LINK_ONLY (CMP0131): link, without ITK's include directories
  target_link_libraries(jointsynth_voxel_imaging PRIVATE "$<LINK_ONLY:${lib}>")
endforeach()
