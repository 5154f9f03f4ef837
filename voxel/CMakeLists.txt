# jointsynth::voxel — grids, kernels, contact measures and modelling. Depends on Eigen only
# (ITK stays inside its IO files).
add_library(jointsynth_voxel
  atomic_file.cc
  body.cc
  contact_area.cc
  error.cc
  grid.cc
  label_body.cc
  marching_cubes.cc
  mesh_io.cc
  mesh_voxelize.cc
  overlap_volume.cc
  smooth_contact_area.cc
  smooth_field.cc
  smooth_overlap_volume.cc
  reformat.cc
  resample.cc
  scan_phantom.cc
  seg_script.cc
  seg_session.cc
  segmentation.cc
  segmentation_io.cc
  shapes.cc
  slice_display.cc
  surface_io.cc
  volume_io.cc
  volume_io_itk.cc
)
add_library(jointsynth::voxel ALIAS jointsynth_voxel)
target_include_directories(jointsynth_voxel PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(jointsynth_voxel PUBLIC Eigen3::Eigen Threads::Threads PRIVATE jointsynth_warnings)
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
  target_link_libraries(jointsynth_voxel PRIVATE "$<LINK_ONLY:${lib}>")
endforeach()
target_link_libraries(jointsynth_voxel PRIVATE ZLIB::ZLIB)  # volume_io.cc checks gzip streams
# Segmentation studio files: PNG (slice_display.cc), gzip NRRD (segmentation_io.cc), toml++ (seg_script.cc), JSON (seg_session.cc).
target_link_libraries(jointsynth_voxel PRIVATE PNG::PNG ZLIB::ZLIB tomlplusplus::tomlplusplus nlohmann_json::nlohmann_json)
