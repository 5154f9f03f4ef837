# One GoogleTest binary per room of voxel/ (tests/voxel/<room>/<name>_test.cc tests voxel/<room>/<name>.h).
jointsynth_add_gtest(voxel_base_tests
  SOURCES
    base/grid_test.cc
    base/warnings_test.cc
  LIBS jointsynth::voxel::base)
jointsynth_add_gtest(voxel_support_tests
  SOURCES
    support/atomic_file_test.cc
    support/input_file_test.cc
    support/parallel_test.cc
  LIBS jointsynth::voxel::support)
jointsynth_add_gtest(voxel_toml_tests
  SOURCES
    toml/strict_toml_test.cc
    toml/toml_precheck_test.cc
  LIBS jointsynth::voxel::toml)
jointsynth_add_gtest(voxel_geometry_tests
  SOURCES
    geometry/marching_cubes_test.cc
    geometry/mesh_clean_test.cc
    geometry/mesh_io_test.cc
    geometry/mesh_voxelize_test.cc
    geometry/shapes_test.cc
    geometry/surface_io_test.cc
  LIBS jointsynth::voxel::geometry)
jointsynth_add_gtest(voxel_contact_tests
  SOURCES
    contact/contact_area_test.cc
    contact/overlap_volume_test.cc
    contact/smooth_contact_area_test.cc
    contact/smooth_contact_surface_test.cc
    contact/smooth_field_test.cc
    contact/smooth_overlap_volume_test.cc
    contact/winkler_layer_test.cc
  LIBS jointsynth::voxel::contact)
jointsynth_add_gtest(voxel_distance_tests
  SOURCES
    distance/closed_mesh_test.cc
    distance/signed_distance_field_test.cc
    distance/triangle_bvh_test.cc
  LIBS jointsynth::voxel::distance)
jointsynth_add_gtest(voxel_imaging_tests
  SOURCES
    imaging/label_body_test.cc
    imaging/reformat_test.cc
    imaging/resample_test.cc
    imaging/scan_phantom_limits_test.cc
    imaging/scan_phantom_test.cc
    imaging/volume_io_hostile_test.cc
    imaging/volume_io_test.cc
  LIBS jointsynth::voxel::imaging ZLIB::ZLIB)
jointsynth_add_gtest(voxel_segmentation_tests
  SOURCES
    segmentation/seg_script_test.cc
    segmentation/seg_session_test.cc
    segmentation/segmentation_io_test.cc
    segmentation/segmentation_test.cc
    segmentation/slice_display_test.cc
  LIBS jointsynth::voxel::segmentation)
