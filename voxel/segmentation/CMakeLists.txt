# jointsynth::voxel::segmentation — the four segmentation tools, sessions with undo, ops scripts, .seg.nrrd IO, slice images.
jointsynth_add_room(
  SOURCES
    seg_script.cc
    seg_session.cc
    segmentation.cc
    segmentation_io.cc
    slice_display.cc
  PUBLIC jointsynth::voxel::imaging
  PRIVATE jointsynth::voxel::toml ZLIB::ZLIB nlohmann_json::nlohmann_json)
