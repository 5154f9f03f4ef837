jointsynth_add_gtest(sim_tests
  SOURCES
    pose_test.cc
    volume_constraint_test.cc
  LIBS jointsynth::sim
  LABELS unit)
