# jointsynth::bridge — Bullet, FCL and OSMesa behind our own types. No bt*/fcl:: type leaves this
# folder's headers.
add_library(jointsynth_bridge
  body_surfaces.cc
  brick_boxes.cc
  broad_phase.cc
  bridge_version.cc
  bullet_scene.cc
  plot.cc
  renderer.cc
  transforms_csv.cc
  video_writer.cc
  vtk_export.cc
  xml_escape.cc
)
add_library(jointsynth::bridge ALIAS jointsynth_bridge)
target_include_directories(jointsynth_bridge PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(jointsynth_bridge
  PUBLIC jointsynth::voxel
  PRIVATE jointsynth_warnings PkgConfig::BULLET64 fcl PkgConfig::CCD PkgConfig::OSMESA PNG::PNG
          PkgConfig::LIBAVFORMAT PkgConfig::LIBAVCODEC PkgConfig::LIBSWSCALE PkgConfig::LIBAVUTIL GIF::GIF
          PkgConfig::PLPLOT)
