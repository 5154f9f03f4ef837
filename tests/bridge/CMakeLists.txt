jointsynth_add_gtest(bridge_tests
  SOURCES
    body_surfaces_test.cc
    broad_phase_test.cc
    bullet_scene_test.cc
    cull_contact_test.cc
    plot_test.cc
    renderer_test.cc
    video_writer_test.cc
    vtk_export_test.cc
  LIBS jointsynth::bridge PkgConfig::LIBAVFORMAT PkgConfig::LIBAVCODEC PkgConfig::LIBAVUTIL GIF::GIF
  LABELS unit)
