jointsynth_add_gtest(voxel_tests
  SOURCES
    atomic_file_test.cc
    contact_area_test.cc
    grid_test.cc
    label_body_test.cc
    marching_cubes_test.cc
    mesh_io_test.cc
    mesh_voxelize_test.cc
    overlap_volume_test.cc
    reformat_test.cc
    resample_test.cc
    scan_phantom_test.cc
    seg_script_test.cc
    seg_session_test.cc
    segmentation_io_test.cc
    segmentation_test.cc
    shapes_test.cc
    smooth_overlap_volume_test.cc
    slice_display_test.cc
    surface_io_test.cc
    volume_io_test.cc
  LIBS jointsynth::voxel
  LABELS unit)
