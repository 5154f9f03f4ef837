# jointsynth::voxel::base — the core every room shares: errors, JOINTSYNTH_DEMAND, warnings as data, the voxel grid and body, the anatomical frame.
jointsynth_add_room(
  SOURCES
    body.cc
    error.cc
    grid.cc
    warnings.cc
  PUBLIC Eigen3::Eigen)
