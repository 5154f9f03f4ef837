# jointsynth::voxel — grids, kernels, contact measures and modelling. Depends on Eigen only
# (ITK stays inside its IO files).
add_library(jointsynth_voxel
  atomic_file.cc
  body.cc
  contact_area.cc
  error.cc
  grid.cc
  marching_cubes.cc
  overlap_volume.cc
  seg_script.cc
  seg_session.cc
  segmentation.cc
  segmentation_io.cc
  shapes.cc
  slice_display.cc
  surface_io.cc
)
add_library(jointsynth::voxel ALIAS jointsynth_voxel)
target_include_directories(jointsynth_voxel PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(jointsynth_voxel PUBLIC Eigen3::Eigen Threads::Threads PRIVATE jointsynth_warnings)
# Segmentation studio files: PNG (slice_display.cc), gzip NRRD (segmentation_io.cc), toml++ (seg_script.cc), JSON (seg_session.cc).
target_link_libraries(jointsynth_voxel PRIVATE PNG::PNG ZLIB::ZLIB tomlplusplus::tomlplusplus nlohmann_json::nlohmann_json)
