# One GoogleTest binary per room of bridge/.
jointsynth_add_gtest(bridge_collision_tests
  SOURCES
    collision/broad_phase_test.cc
    collision/bullet_scene_test.cc
    collision/cull_contact_test.cc
  LIBS jointsynth::bridge::collision jointsynth::voxel::contact)
jointsynth_add_gtest(bridge_render_tests
  SOURCES
    render/plot_test.cc
    render/renderer_test.cc
    render/shared_library_test.cc
    render/video_writer_test.cc
  LIBS jointsynth::bridge::render PkgConfig::LIBAVFORMAT PkgConfig::LIBAVCODEC PkgConfig::LIBAVUTIL GIF::GIF
  ENV "${jointsynth_render_test_environment}")
