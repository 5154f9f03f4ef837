# jointsynth::bridge::collision — Bullet (the scene of voxel compound bodies) and FCL (brick culling).
add_library(jointsynth_bridge_collision
  brick_boxes.cc
  broad_phase.cc
  bullet_scene.cc
)
add_library(jointsynth::bridge::collision ALIAS jointsynth_bridge_collision)
target_include_directories(jointsynth_bridge_collision PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(jointsynth_bridge_collision
  PUBLIC jointsynth::voxel::base
  PRIVATE jointsynth_warnings PkgConfig::BULLET64 fcl PkgConfig::CCD)
