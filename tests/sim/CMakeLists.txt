# One GoogleTest binary per room of sim/.
jointsynth_add_gtest(sim_scene_tests
  SOURCES
    scene/pose_test.cc
    scene/real_scenes_test.cc
    scene/scene_file_test.cc
  LIBS jointsynth::sim::run)
jointsynth_add_gtest(sim_search_tests
  SOURCES
    search/axis_fit_test.cc
    search/fletcher_reeves_test.cc
    search/volume_constraint_test.cc
  LIBS jointsynth::sim::search)
jointsynth_add_gtest(sim_run_tests
  SOURCES
    run/body_surfaces_test.cc
    run/run_report_test.cc
    run/state_text_test.cc
    run/vtk_export_test.cc
  LIBS jointsynth::sim::run GIF::GIF)
jointsynth_add_gtest(sim_validation_tests
  SOURCES
    validation/phantom_validation_test.cc
    validation/screw_phantom_test.cc
  LIBS jointsynth::sim::validation)
