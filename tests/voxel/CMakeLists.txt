jointsynth_add_gtest(voxel_tests
  SOURCES
    contact_area_test.cc
    grid_test.cc
    marching_cubes_test.cc
    overlap_volume_test.cc
    shapes_test.cc
    surface_io_test.cc
  LIBS jointsynth::voxel
  LABELS unit)
