# jointsynth::bridge::render — OSMesa off-screen rendering, MP4/GIF/PNG writers, PLplot plots.
add_library(jointsynth_bridge_render
  plot.cc
  renderer.cc
  video_writer.cc
)
add_library(jointsynth::bridge::render ALIAS jointsynth_bridge_render)
target_include_directories(jointsynth_bridge_render PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(jointsynth_bridge_render
  PUBLIC jointsynth::voxel::base jointsynth::voxel::geometry
  PRIVATE jointsynth_warnings PkgConfig::OSMESA PNG::PNG PkgConfig::LIBAVFORMAT PkgConfig::LIBAVCODEC PkgConfig::LIBSWSCALE PkgConfig::LIBAVUTIL GIF::GIF PkgConfig::PLPLOT)
