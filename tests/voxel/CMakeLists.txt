jointsynth_add_gtest(voxel_tests
  SOURCES
    grid_test.cc
    overlap_volume_test.cc
    shapes_test.cc
  LIBS jointsynth::voxel
  LABELS unit)
