jointsynth_add_gtest(sim_tests
  SOURCES
    pose_test.cc
  LIBS jointsynth::sim
  LABELS unit)
