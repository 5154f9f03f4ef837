# The segmentation studio's server, in-process (label unit), and its browser test (label e2e).
jointsynth_add_gtest(studio_tests
  SOURCES
    studio_server_test.cc
  LIBS jointsynth_studio PkgConfig::HTTPLIB nlohmann_json::nlohmann_json
  LABELS unit)
include(studio_e2e/studio_e2e.cmake)
