# jointsynth::voxel::contact — the narrow phase: kernel overlap and contact area (thesis), their smooth versions (robust).
add_library(jointsynth_voxel_contact
  contact_area.cc
  overlap_volume.cc
  smooth_contact_area.cc
  smooth_field.cc
  smooth_overlap_volume.cc
  surface_samples.cc
  winkler_layer.cc
)
add_library(jointsynth::voxel::contact ALIAS jointsynth_voxel_contact)
target_include_directories(jointsynth_voxel_contact PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(jointsynth_voxel_contact
  PUBLIC jointsynth::voxel::geometry jointsynth::voxel::distance
  PRIVATE jointsynth_warnings)
