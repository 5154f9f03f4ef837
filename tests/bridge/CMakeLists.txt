# One GoogleTest binary per room of bridge/.
jointsynth_add_gtest(bridge_collision_tests
  SOURCES
    collision/broad_phase_test.cc
    collision/bullet_scene_test.cc
    collision/cull_contact_test.cc
  LIBS jointsynth::bridge::collision jointsynth::voxel::contact)
# Under AddressSanitizer the render tests run without its leak check (see below).
set(render_test_environment "")
if(JOINTSYNTH_SANITIZE)
  set(render_test_environment "ASAN_OPTIONS=set:detect_leaks=0:abort_on_error=1")
endif()
jointsynth_add_gtest(bridge_render_tests
  SOURCES
    render/plot_test.cc
    render/renderer_test.cc
    render/shared_library_test.cc
    render/video_writer_test.cc
  LIBS jointsynth::bridge::render PkgConfig::LIBAVFORMAT PkgConfig::LIBAVCODEC PkgConfig::LIBAVUTIL GIF::GIF
  # Under AddressSanitizer, without its leak check: in this binary LeakSanitizer's tracer crashed
  # ("Tracer caught signal 11", while it suspends the process's threads, llvmpipe's among them) after
  # some renderer tests had passed, in one or two tests that moved with the code's layout (the same
  # tests passed run directly, not under ctest); the crash is in the sanitizer, not in a test. Memory
  # errors are still caught; the other binaries that render keep the leak check.
  ENV "${render_test_environment}")
