# jointsynth::bridge::render — OSMesa off-screen rendering, FreeType captions, MP4/GIF/PNG writers, PLplot plots.
add_library(jointsynth_bridge_render
  caption.cc
  plot.cc
  renderer.cc
  video_writer.cc
)
add_library(jointsynth::bridge::render ALIAS jointsynth_bridge_render)
target_include_directories(jointsynth_bridge_render PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(jointsynth_bridge_render
  PUBLIC jointsynth::voxel::base jointsynth::voxel::geometry jointsynth::voxel::imaging
  PRIVATE jointsynth_warnings PkgConfig::OSMESA PkgConfig::LIBAVFORMAT PkgConfig::LIBAVCODEC PkgConfig::LIBSWSCALE PkgConfig::LIBAVUTIL GIF::GIF PkgConfig::PLPLOT Freetype::Freetype)
target_compile_definitions(jointsynth_bridge_render PRIVATE
  JOINTSYNTH_DEFAULT_CAPTION_FONT="${JOINTSYNTH_CAPTION_FONT}")
