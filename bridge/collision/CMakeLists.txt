# jointsynth::bridge::collision — Bullet (the scene of voxel compound bodies) and FCL (brick culling).
jointsynth_add_room(
  SOURCES
    brick_boxes.cc
    broad_phase.cc
    bullet_scene.cc
  PUBLIC jointsynth::voxel::support
  PRIVATE PkgConfig::BULLET64 fcl PkgConfig::CCD)
