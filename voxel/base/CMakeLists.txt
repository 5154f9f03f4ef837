# jointsynth::voxel::base — errors, number formatting, input limits, demands, parallel loops, hashing, atomic files, warnings as data, the voxel grid and body.
add_library(jointsynth_voxel_base
  atomic_file.cc
  toml_precheck.cc
  body.cc
  error.cc
  format.cc
  grid.cc
  input_file.cc
  warnings.cc
  xml_escape.cc
)
add_library(jointsynth::voxel::base ALIAS jointsynth_voxel_base)
target_include_directories(jointsynth_voxel_base PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(jointsynth_voxel_base
  PUBLIC Eigen3::Eigen Threads::Threads
  PRIVATE jointsynth_warnings)
