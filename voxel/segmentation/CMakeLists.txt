# jointsynth::voxel::segmentation — the four segmentation tools, sessions with undo, ops scripts, .seg.nrrd IO, slice images.
add_library(jointsynth_voxel_segmentation
  seg_script.cc
  seg_session.cc
  segmentation.cc
  segmentation_io.cc
  slice_display.cc
)
add_library(jointsynth::voxel::segmentation ALIAS jointsynth_voxel_segmentation)
target_include_directories(jointsynth_voxel_segmentation PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(jointsynth_voxel_segmentation
  PUBLIC jointsynth::voxel::imaging
  PRIVATE jointsynth_warnings ZLIB::ZLIB tomlplusplus::tomlplusplus nlohmann_json::nlohmann_json)
