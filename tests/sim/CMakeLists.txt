jointsynth_add_gtest(sim_tests
  SOURCES
    pose_test.cc
    scene_file_test.cc
    fletcher_reeves_test.cc
    axis_fit_test.cc
    volume_constraint_test.cc
    screw_phantom_test.cc
    phantom_validation_test.cc
    real_scenes_test.cc
    run_report_test.cc
  LIBS jointsynth::sim GIF::GIF
  LABELS unit)
