# One GoogleTest binary per room of sim/.
jointsynth_add_gtest(sim_scene_tests
  SOURCES
    scene/joint_coordinates_test.cc
    scene/joint_scene_test.cc
    scene/pose_test.cc
    scene/real_scenes_test.cc
    scene/scene_file_limits_test.cc
    scene/scene_file_test.cc
  LIBS jointsynth::sim::run)
jointsynth_add_gtest(sim_search_tests
  SOURCES
    search/axis_fit_test.cc
    search/congruence_search_test.cc
    search/contact_evaluator_test.cc
    search/contact_restraint_test.cc
    search/fletcher_reeves_test.cc
    search/load_solve_test.cc
    search/method_test.cc
    search/path_search_test.cc
    search/placement_test.cc
    search/pose_measure_fields_test.cc
    search/volume_constraint_limits_test.cc
    search/volume_constraint_test.cc
  LIBS jointsynth::sim::search)
jointsynth_add_gtest(sim_run_tests
  SOURCES
    run/body_surfaces_test.cc
    run/contact_depth_test.cc
    run/opensim_export_test.cc
    run/run_files_format_test.cc
    run/run_files_test.cc
    run/run_report_test.cc
    run/simulation_test.cc
    run/stability_test.cc
    run/surface_export_test.cc
    run/vtk_export_test.cc
  LIBS jointsynth::sim::run GIF::GIF ZLIB::ZLIB
  ENV "${jointsynth_render_test_environment}")
jointsynth_add_gtest(sim_validation_tests
  SOURCES
    validation/phantom_validation_test.cc
    validation/screw_phantom_limits_test.cc
    validation/screw_phantom_test.cc
  LIBS jointsynth::sim::validation)
jointsynth_add_gtest(sim_invivo_tests
  SOURCES
    invivo/kinematics_test.cc
    invivo/invivo_test.cc
  LIBS jointsynth::sim::invivo jointsynth::sim::validation)
jointsynth_add_gtest(sim_rom_tests
  SOURCES
    rom/rom_page_test.cc
    rom/rom_test.cc
  LIBS jointsynth::sim::rom jointsynth::sim::validation)
