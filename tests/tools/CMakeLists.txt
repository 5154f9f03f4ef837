# The segmentation studio's server, in-process (label unit), and its browser test (label e2e).
jointsynth_add_gtest(studio_tests
  SOURCES
    studio_server_test.cc
  LIBS jointsynth_studio PkgConfig::HTTPLIB nlohmann_json::nlohmann_json
  LABELS unit)
include(studio_e2e/studio_e2e.cmake)
include(report_e2e/report_e2e.cmake)
# The `jointsynth` executable end to end (label unit; the long kill-and-resume case is `validate`).
jointsynth_add_gtest(cli_tests
  SOURCES
    cli_test.cc
    invivo_cli_test.cc
    joint_scene_cli_test.cc
  LIBS nlohmann_json::nlohmann_json Eigen3::Eigen
  LABELS unit
  ENV "${jointsynth_render_test_environment}")
target_compile_definitions(cli_tests PRIVATE JOINTSYNTH_EXE="$<TARGET_FILE:jointsynth>")
add_dependencies(cli_tests jointsynth)
