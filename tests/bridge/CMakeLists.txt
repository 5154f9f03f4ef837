jointsynth_add_gtest(bridge_tests
  SOURCES
    plot_test.cc
    renderer_test.cc
    video_writer_test.cc
    vtk_export_test.cc
  LIBS jointsynth::bridge PkgConfig::LIBAVFORMAT PkgConfig::LIBAVCODEC PkgConfig::LIBAVUTIL GIF::GIF
  LABELS unit)
